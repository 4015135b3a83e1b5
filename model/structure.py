"""The model's constant structure as one vector, and its change with the gearbox's values.

A model's equations (:meth:`.dynamics.PlanetaryModel._equations`) hold, besides the mesh
stiffnesses and the parameter vector, constant matrices assembled from the gearbox's
structural values: the inverse inertia matrix, the springs and dampers of the shafts, pins
and bearings, the load vector with the shafts' static twists, the mesh damping per ratio
(Eq. 7) and, in the rotating frame, its gyroscopic and centripetal terms. This module lays
them out as one vector ``s`` (:func:`structure_vector`), so that the affine form can
differentiate the equations in ``s`` exactly (:mod:`.affine_form`), and names the structural
values a healthy gearbox's recordings may tune (:data:`STRUCTURAL_VALUES`): damping ratios,
the planet pin stiffness, the shafts' and bearings' stiffness, each member's inertia and the
planet mass.

A structural value moves ``s`` through the closed-form assembly of the torque balance
(:func:`.torque_balance.assemble_torque_balance`, Eqs. 1-7); :func:`structure_derivative`
differentiates that algebra by central differences of a relative step of 1e-6 (no
integration is involved: the error is of order 1e-10 of the change, against the 1e-7 of the
collocation itself), and the equations' derivative in ``s`` is exact.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = [
    "STRUCTURAL_VALUES",
    "StructuralValue",
    "own_structure",
    "structural_value",
    "structure_at",
    "structure_derivative",
    "structure_layout",
    "structure_pieces",
    "structure_vector",
    "with_structural_values",
]

#: Relative step of :func:`structure_derivative` [-].
RELATIVE_STEP = 1e-6


@dataclass(frozen=True)
class StructuralValue:
    """One value of the gearbox that its model's constant structure depends on.

    Attributes
    ----------
    name : str
        Its name in a baseline's report, e.g. ``torsional_damping_ratio``.
    unit : str
        Its SI unit ('-' for a ratio).
    description : str
    get : callable
        ``get(params) -> float`` from :class:`.parameters.PlanetaryModelParameters`.
    put : callable
        ``put(params, value) -> params`` with the value replaced.
    """

    name: str
    unit: str
    description: str
    get: Callable
    put: Callable


def _replace(obj, **changes):
    return dataclasses.replace(obj, **changes)


def _damping(field: str) -> tuple[Callable, Callable]:
    def get(params):
        return float(getattr(params.damping, field))

    def put(params, value):
        return _replace(params, damping=_replace(params.damping, **{field: float(value)}))

    return get, put


def _inertia(member: int) -> tuple[Callable, Callable]:
    def get(params):
        return float(params.gearset.inertias[member])

    def put(params, value):
        g = params.gearset
        given = list(g.inertias)  # the estimates made explicit: the others stay as they were
        given[member] = float(value)
        return _replace(params, gearset=_replace(g, given_inertias=tuple(given)))

    return get, put


def _planet_mass() -> tuple[Callable, Callable]:
    def get(params):
        return float(params.gearset.planet_mass)

    def put(params, value):
        g = params.gearset
        masses = list(g.masses)
        masses[1] = float(value)
        # the inertias stay as they were: the mass alone moves (pins, carrier, bearings)
        gearset = _replace(g, masses=tuple(masses), given_inertias=g.inertias)
        return _replace(params, gearset=gearset)

    return get, put


def _pin_stiffness() -> tuple[Callable, Callable]:
    def get(params):
        sh = params.shafts
        values = [sh.pin_stiffness(i) for i in range(params.gearset.planets)]
        return float(np.mean(values))

    def put(params, value):
        sh = params.shafts
        if sh.planet_pin_stiffnesses:  # each planet's own: scaled together
            scale = float(value) / get(params)
            own = tuple(k * scale for k in sh.planet_pin_stiffnesses)
            return _replace(params, shafts=_replace(sh, planet_pin_stiffnesses=own))
        return _replace(params, shafts=_replace(sh, planet_pin_stiffness=float(value)))

    return get, put


def _shaft(member: str) -> tuple[Callable, Callable]:
    def get(params):
        return float(getattr(params.shafts, member).stiffness)

    def put(params, value):
        sh = params.shafts
        shaft = _replace(getattr(sh, member), stiffness=float(value), diameter=None, length=None)
        return _replace(params, shafts=_replace(sh, **{member: shaft}))

    return get, put


def _bearing(field: str) -> tuple[Callable, Callable]:
    def get(params):
        return float(getattr(params.options.bearings, field))

    def put(params, value):
        o = params.options
        bearings = _replace(o.bearings, **{field: float(value)})
        return _replace(params, options=_replace(o, bearings=bearings))

    return get, put


def _table() -> tuple[StructuralValue, ...]:
    rows = [
        ("torsional_damping_ratio", "-", "xi_t of Eq. 6 (shafts, ring support)",
         _damping("torsional")),
        ("planet_pin_damping_ratio", "-", "damping ratio of the planet pins",
         _damping("planet_pin")),
        ("planet_pin_stiffness", "N/m", "k_pi of Eq. 2 (mean over the planets)",
         _pin_stiffness()),
        ("sun_inertia", "kg m^2", "the sun's polar moment of inertia", _inertia(0)),
        ("planet_inertia", "kg m^2", "one planet's polar moment of inertia", _inertia(1)),
        ("ring_inertia", "kg m^2", "the ring's polar moment of inertia", _inertia(2)),
        ("carrier_inertia", "kg m^2", "the carrier's polar moment of inertia", _inertia(3)),
        ("planet_mass", "kg", "one planet's mass (pins, carrier, bearings)", _planet_mass()),
        ("sun_shaft_stiffness", "N m/rad", "the sun shaft's torsional stiffness (Eq. 5)",
         _shaft("sun")),
        ("ring_support_stiffness", "N m/rad", "the ring support's torsional stiffness",
         _shaft("ring")),
        ("carrier_shaft_stiffness", "N m/rad", "the carrier shaft's stiffness (Eq. 5)",
         _shaft("carrier")),
        ("sun_bearing_stiffness", "N/m", "the sun bearing (translational model)",
         _bearing("sun")),
        ("ring_bearing_stiffness", "N/m", "the ring bearing (translational model)",
         _bearing("ring")),
        ("carrier_bearing_stiffness", "N/m", "the carrier bearing (translational model)",
         _bearing("carrier")),
        ("sun_bearing_damping_ratio", "-", "the sun bearing's damping ratio",
         _bearing("sun_damping")),
        ("ring_bearing_damping_ratio", "-", "the ring bearing's damping ratio",
         _bearing("ring_damping")),
        ("carrier_bearing_damping_ratio", "-", "the carrier bearing's damping ratio",
         _bearing("carrier_damping")),
    ]  # fmt: skip
    return tuple(StructuralValue(n, u, d, get, put) for n, u, d, (get, put) in rows)


STRUCTURAL_VALUES = _table()
"""Every structural value a baseline may tune, in this order."""

_BY_NAME = {v.name: v for v in STRUCTURAL_VALUES}


def structural_value(name: str) -> StructuralValue:
    """The structural value of that name; ValueError listing the names otherwise."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ValueError(f"structural value {name!r} is not one of {', '.join(_BY_NAME)}") from None


def with_structural_values(params, values: dict):
    """``params`` with the named structural values replaced."""
    for name, value in values.items():
        params = structural_value(name).put(params, value)
    return params


def structure_layout(model) -> tuple[tuple[str, tuple[int, ...]], ...]:
    """The pieces of ``s`` in order, with their shapes."""
    n = model.balance.size
    planets = model.balance.sun_deflection.shape[0]
    layout = [
        ("inverse_mass", (n, n)),
        ("stiffness", (n, n)),
        ("damping", (n, n)),
        ("load_per_torque", (n,)),
        ("sun_planet_damping", ()),
        ("ring_planet_damping", ()),
        # each mesh's deflection and force vectors: where the planets sit
        # (:mod:`.planet_positions`), fixed by every other structural value
        ("sun_deflection", (planets, n)),
        ("ring_deflection", (planets, n)),
        ("sun_force", (planets, n)),
        ("ring_force", (planets, n)),
    ]
    if model.balance.gyroscopic is not None:
        layout += [
            ("gyroscopic", (n, n)),
            ("centripetal_stiffness", (n, n)),
            ("centrifugal_load", (n,)),
        ]
    return tuple(layout)


def _numeric_pieces(model) -> dict:
    b = model.balance
    pieces = {
        "inverse_mass": model._inverse_mass,
        "stiffness": b.stiffness,
        "damping": b.damping,
        "load_per_torque": model.load_per_torque,
        "sun_planet_damping": b.sun_planet_damping,
        "ring_planet_damping": b.ring_planet_damping,
        "sun_deflection": b.sun_deflection,
        "ring_deflection": b.ring_deflection,
        "sun_force": b.sun_force,
        "ring_force": b.ring_force,
    }
    if b.gyroscopic is not None:
        pieces["gyroscopic"] = b.gyroscopic
        pieces["centripetal_stiffness"] = b.centripetal_stiffness
        pieces["centrifugal_load"] = b.centrifugal_load
    return pieces


def structure_vector(model) -> np.ndarray:
    """``s`` of ``model``: its pieces flattened row by row, in :func:`structure_layout`'s
    order."""
    pieces = _numeric_pieces(model)
    return np.concatenate(
        [np.ravel(np.asarray(pieces[name], dtype=float)) for name, _ in structure_layout(model)]
    )


def structure_pieces(model, s) -> dict:
    """The pieces of a CasADi vector ``s`` (laid out as :func:`structure_vector`), shaped
    as the equations use them (matrices, column vectors, scalars)."""
    out, start = {}, 0
    for name, shape in structure_layout(model):
        size = int(np.prod(shape)) if shape else 1
        piece = s[start : start + size]
        if len(shape) == 2:
            piece = ca.reshape(piece, shape[1], shape[0]).T  # row by row
        out[name] = piece
        start += size
    return out


def own_structure(model) -> dict:
    """The model's own pieces as CasADi constants (what its equations use by default)."""
    pieces = _numeric_pieces(model)
    out = {}
    for name, shape in structure_layout(model):
        value = np.asarray(pieces[name], dtype=float)
        out[name] = float(value) if not shape else ca.DM(value)
    return out


def structure_at(model, params) -> np.ndarray:
    """``s`` of ``model``'s gear set with the structural values of ``params`` (the same
    excitation, the same coordinates): the numeric assembly alone, no symbolic model."""
    twin = type(model)(params, model.excitation, symbolic=False)
    if twin.balance.dofs != model.balance.dofs:
        raise ValueError(
            f"the structural values change the coordinates ({model.balance.dofs} to "
            f"{twin.balance.dofs}): a rigid or free member cannot be tuned"
        )
    return structure_vector(twin)


def structure_derivative(model, params, name: str) -> np.ndarray:
    """``d s / d value`` of the structural value ``name`` at ``params`` [per its unit]
    (central differences of the assembly, :data:`RELATIVE_STEP`)."""
    value = structural_value(name)
    x = value.get(params)
    if not (math.isfinite(x) and x > 0):
        raise ValueError(f"{name}={x!r}: only a finite value above zero can be tuned")
    h = RELATIVE_STEP * x
    up = structure_at(model, value.put(params, x + h))
    down = structure_at(model, value.put(params, x - h))
    return (up - down) / (2 * h)
