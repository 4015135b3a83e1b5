"""The planets' position errors as values a model can be moved along, without a rebuild.

A planet ``i`` off its nominal angle by ``delta_i`` moves three things of the model:

* its meshes' phases (``-Z_s psi_i / 2 pi`` on the sun, ``Z_r psi_i / 2 pi`` on the ring,
  :attr:`.geometry.PlanetaryGearSet.sun_planet_phases`), hence both mesh stiffnesses of
  that planet along the carrier angle, and where a faulty tooth meets it;
* the angles of its lines of action (``psi_i - alpha``), hence the transmission error an
  offset sun puts on them (:func:`.dynamics.sun_transmission_errors`);
* in the translational-torsional model, the directions its mesh forces act in (the
  constant structure, :mod:`.structure`).

The mesh-stiffness series, the tooth pulses and the torque balance's algebra are the same
functions of the gear set, so a model at other position errors is the same excitation on
another gear set (:meth:`.excitation.MeshExcitation.on_gearset`) and the same affine form
with the structure and the line angles of the new one (:func:`form_at`,
:meth:`.affine_form.AffineForm.at_model`): no potential-energy mesh model is rebuilt
(3.5-10 s). A common rotation of every planet is a rotation of the carrier's zero, which the
encoder offset already is, so planet 0 is the reference and planets ``1..N-1`` are the
values (:func:`position_error_names`).

:func:`position_direction` is the derivative of the model's right-hand side along one
planet's error: central differences of the excitations and of the structure's closed-form
assembly (no integration; both are analytic in the angle, so the step's error is of the
order of rounding), summed into one direction of the affine form.
"""

from __future__ import annotations

import copy
import dataclasses
import re

from .affine_form import ExcitationDirection, SumDirection
from .structure import structure_vector

__all__ = [
    "POSITION_STEP",
    "form_at",
    "is_position_error",
    "position_direction",
    "position_error",
    "position_error_names",
    "position_planet",
    "with_position_errors",
]

POSITION_STEP = 1e-6
"""Step of :func:`position_direction`'s central differences [rad] (0.2 um of bore position at
a 39 mm carrier radius; the stiffness is a Fourier series in the mesh position, so the
truncation error is ``(Z_r h)^2 / 6`` of the change, 1e-9)."""

_NAME = re.compile(r"^planet_(?P<planet>[0-9]+)_position_error$")


def position_error_names(planets: int) -> tuple[str, ...]:
    """``planet_i_position_error`` for ``i = 1..N-1`` (planet 0 is the reference)."""
    return tuple(f"planet_{i}_position_error" for i in range(1, int(planets)))


def is_position_error(name) -> bool:
    """Whether ``name`` names a planet's position error."""
    return isinstance(name, str) and _NAME.match(name) is not None


def position_planet(name: str, planets: int) -> int:
    """The planet a position error's name names; ValueError unless ``1 <= i < N``."""
    match = _NAME.match(name) if isinstance(name, str) else None
    if match is None or not 1 <= int(match["planet"]) < int(planets):
        raise ValueError(
            f"{name!r} is not a planet's position error of this set: "
            f"{', '.join(position_error_names(planets)) or 'none (one planet)'}"
        )
    return int(match["planet"])


def position_error(params, name: str) -> float:
    """The position error ``name`` of ``params``' gear set [rad] (0 where none is given)."""
    g = params.gearset
    i = position_planet(name, g.planets)
    return float(g.position_errors[i])


def with_position_errors(params, values: dict):
    """``params`` with the named planets' position errors [rad] replaced (the others kept)."""
    g = params.gearset
    errors = list(g.position_errors)
    for name, value in values.items():
        errors[position_planet(name, g.planets)] = float(value)
    gearset = dataclasses.replace(g, planet_position_errors=tuple(errors))
    return dataclasses.replace(params, gearset=gearset)


def form_at(form, params):
    """The affine ``form`` of the model at ``params``' planet positions: its excitation on
    the new gear set, the structure and the lines of action of the new assembly."""
    model = form.model
    excitation = model.excitation.on_gearset(params.gearset)
    twin = type(model)(params, excitation, symbolic=False)
    if twin.balance.dofs != model.balance.dofs:
        raise ValueError(f"the planets' positions change the coordinates of {model.balance.dofs}")
    moved = copy.copy(model)
    moved.params = params
    moved.excitation = excitation
    moved.balance = twin.balance
    return form.at_model(moved, structure_vector(twin))


def position_direction(form, p, name: str, params=None, step=POSITION_STEP) -> SumDirection:
    """The direction of the model's right-hand side along the position error ``name``, per
    radian, at parameters ``p``.

    ``form`` is the model's affine form at ``params`` (default the form's model's own: pass
    them where the form's structure was moved, :meth:`.affine_form.AffineForm.at_structure`,
    so that the differences are taken about the same gearbox).
    """
    params = form.model.params if params is None else params
    x = position_error(params, name)
    up = form_at(form, with_position_errors(params, {name: x + step}))
    down = form_at(form, with_position_errors(params, {name: x - step}))
    structure = form.structure_direction(name, p, (up.structure - down.structure) / (2 * step))

    def difference(a, b):
        if a is None and b is None:
            return None
        a = 0.0 if a is None else a
        b = 0.0 if b is None else b
        return (a - b) / (2.0 * step)

    def changes(phi):
        e_up, e_down = up.excitations(phi, p), down.excitations(phi, p)
        return (
            difference(e_up.k, e_down.k),
            difference(e_up.error, e_down.error),
            difference(e_up.rate, e_down.rate),
        )

    return SumDirection(name, (structure, ExcitationDirection(name, changes)))
