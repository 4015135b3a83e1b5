"""Checks of a scenario as a whole, made when it is loaded, before anything is computed.

The schema checks each key on its own (type and range); these check what the keys mean
together, so that ``planetias scenario`` refuses what ``record``, ``run`` or ``stiffness``
would fail on later:

* :func:`check_meshing`: the gear set's two meshes engage (no interference, a positive
  contact on both flanks) and every tooth has a positive thickness at its base circle. A
  failure names the keys that decide it, with their values, and by how much it misses.
* :func:`check_record_memory`: the largest record a command makes of the scenario fits in
  memory (:func:`record_memory_bytes`).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from typing import Any

from .errors import ScenarioError, show_value

__all__ = [
    "MEMORY_FRACTION",
    "RECORD_ARRAYS",
    "RECORD_OVERSAMPLE",
    "check_meshing",
    "check_record_memory",
    "physical_memory_bytes",
    "record_memory_bytes",
    "record_states",
]

#: Samples per encoder line of the largest simulation a command makes (``record``: 16).
RECORD_OVERSAMPLE = 16

#: Arrays of the record's length and of the state's width held at once (the solution's
#: states, their derivatives for the Hermite edge search, the outputs derived from them and
#: the copies made on the way). Measured for ``planetias record paper/sun_fault`` (then at
#: 4 samples a line): the peak resident memory grows by 721 MB from 2 to 60 carrier
#: revolutions, 1243 B per simulated sample, 11.1 arrays of 14 states; 12 keeps a margin.
RECORD_ARRAYS = 12

#: Share of the machine's physical memory a record may take.
MEMORY_FRACTION = 0.25


def _value(document: Mapping[str, Any], path: str) -> Any:
    node: Any = document
    for part in path.split("."):
        node = node.get(part) if isinstance(node, Mapping) else None
    return node


def _keys_text(
    document: Mapping[str, Any],
    paths: tuple[str, ...],
    overridden: frozenset[str],
    derived: Mapping[str, str],
) -> str:
    parts = []
    for path in paths:
        value = _value(document, path)
        text = f"{path} = {show_value(value)}"
        if value is None and path in derived:
            text += f" ({derived[path]})"
        if path in overridden:
            text += " (from --set)"
        parts.append(text)
    return ", ".join(parts)


_MESH_KEYS = {
    "sun_planet": (
        "gearset.teeth.sun",
        "gearset.teeth.planet",
        "gearset.center_distance_mm",
        "gearset.profile_shift.sun",
        "gearset.profile_shift.planet",
    ),
    "ring_planet": (
        "gearset.teeth.sun",
        "gearset.teeth.planet",
        "gearset.teeth.ring",
        "gearset.center_distance_mm",
        "gearset.profile_shift.planet",
        "gearset.profile_shift.ring",
        "gearset.ring_tip",
    ),
}
_TOOTH_KEYS = {
    "sun": ("gearset.teeth.sun", "gearset.teeth.planet", "gearset.profile_shift.sun"),
    "planet": ("gearset.teeth.planet", "gearset.profile_shift.planet"),
    "ring": (
        "gearset.teeth.sun",
        "gearset.teeth.planet",
        "gearset.teeth.ring",
        "gearset.center_distance_mm",
        "gearset.profile_shift.ring",
    ),
}
_MISSES = {
    "approach": "the contact has no approach: the driven gear's tip does not reach the "
    "line of action before the pitch point",
    "recess": "the contact has no recess: the driver's tip does not reach the line of action "
    "after the pitch point",
    "driven roll at the end of contact": "the driver's tip cuts into the driven gear below "
    "its base circle (interference)",
    "driver roll at the start of contact": "the driven gear's tip cuts into the driver below "
    "its base circle (interference)",
}


def _number_in(message: str) -> float | None:
    match = re.search(r"(?:is |=)(-?[0-9.]+(?:e-?[0-9]+)?)", message)
    return float(match.group(1)) if match else None


def check_meshing(
    gearset: Any,
    document: Mapping[str, Any],
    overridden: frozenset[str] = frozenset(),
    source: str | None = None,
) -> None:
    """Refuse a gear set whose meshes cannot engage or whose teeth have no thickness.

    Parameters
    ----------
    gearset : PlanetaryGearSet
        The gear set built from ``document``.
    document : mapping
        The validated scenario document (file units), for the keys in the message.
    overridden : set of str
        Keys set by ``--set`` (marked in the message).
    source : str, optional
        The file, for the message.

    Raises
    ------
    ScenarioError
        Naming the mesh or gear, by how much it misses [mm or deg], and the keys (with their
        values; derived ones with what they were derived to) that make it so.
    """
    from planetias.model.geometry import GearGeometryError
    from planetias.model.mesh_stiffness import mesh_kinematics
    from planetias.model.tooth_profile import ToothSection

    derived = {
        "gearset.center_distance_mm": f"derived: {gearset.center_distance * 1e3:.4g} mm",
        "gearset.profile_shift.sun": f"derived: {gearset.sun.profile_shift:.4g}",
        "gearset.profile_shift.ring": f"derived: {gearset.ring.profile_shift:.4g}",
    }
    for mesh in ("sun_planet", "ring_planet"):
        try:
            mesh_kinematics(gearset, mesh)
        except GearGeometryError as error:
            text = str(error)
            name = text.partition(" is ")[0]
            amount = _number_in(text)
            if name in _MISSES and amount is not None:
                what = (
                    f"{_MISSES[name]}: {name} {amount * 1e3:.4g} mm, "
                    f"{-amount * 1e3:.4g} mm short of a contact"
                )
            else:
                what = text
            keys = _keys_text(document, _MESH_KEYS[mesh], overridden, derived)
            raise ScenarioError(
                f"gearset: the {mesh.replace('_', '-')} pair cannot mesh: {what}; "
                f"decided by {keys}",
                source=source,
                key="gearset",
            ) from None
    for member in ("sun", "planet", "ring"):
        gear = getattr(gearset, member)
        try:
            ToothSection.from_gear(gear)
        except GearGeometryError:
            angle = gear.base_half_tooth_angle
            keys = _keys_text(document, _TOOTH_KEYS[member], overridden, derived)
            shape = (
                "flanks, extended inwards to the base circle, cross before it"
                if gear.internal
                else "teeth come to a point above the base circle"
            )
            raise ScenarioError(
                f"gearset: the {member}'s {shape}: their half angle at the base circle is "
                f"{math.degrees(angle):.4g} deg, {abs(math.degrees(angle)):.4g} deg short of "
                f"the positive angle the tooth section of Eqs. 9-11 needs; decided by {keys}",
                source=source,
                key=f"gearset.teeth.{member}",
            ) from None


def physical_memory_bytes() -> int | None:
    """The machine's physical memory [bytes], or None where it cannot be told."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def record_states(planets: int, pin_dofs: bool = True, translational: bool = False) -> int:
    """Most states of the model [-]: positions and speeds of the four central members, the
    ``N`` planets and (``pin_compliant``) their ``N`` pin deflections; with the
    translational-torsional model, three coordinates for each of the ``N + 3`` bodies."""
    if translational:
        return 2 * 3 * (planets + 3)
    return 2 * (4 + (2 if pin_dofs else 1) * planets)


def record_memory_bytes(
    carrier_revolutions: float,
    ppr: int,
    planets: int,
    pin_dofs: bool = True,
    translational: bool = False,
) -> float:
    """Memory the largest record of a scenario needs [bytes].

    ``revolutions x PPR x RECORD_OVERSAMPLE`` samples, each of :func:`record_states` states
    as 8-byte floats, ``RECORD_ARRAYS`` times.
    """
    states = record_states(planets, pin_dofs, translational)
    samples = carrier_revolutions * ppr * RECORD_OVERSAMPLE + 1
    return samples * states * 8.0 * RECORD_ARRAYS


def check_record_memory(
    document: Mapping[str, Any],
    overridden: frozenset[str] = frozenset(),
    source: str | None = None,
    available: int | None = None,
) -> None:
    """Refuse a scenario whose record would take more than MEMORY_FRACTION of the memory.

    Raises
    ------
    ScenarioError
        With the estimate, the limit, and the keys that set it.
    """
    available = physical_memory_bytes() if available is None else available
    if available is None:
        return
    revolutions = _value(document, "simulation.carrier_revolutions")
    ppr = _value(document, "encoder.ppr")
    planets = _value(document, "gearset.planets")
    balance = _value(document, "model.torque_balance")
    pins = balance == "pin_compliant"
    translational = _value(document, "model.dofs") == "translational_torsional"
    need = record_memory_bytes(revolutions, ppr, planets, pins, translational)
    states = record_states(planets, pins, translational)
    limit = MEMORY_FRACTION * available
    if need <= limit:
        return
    marks = {
        "rev": " (from --set)" if "simulation.carrier_revolutions" in overridden else "",
        "ppr": " (from --set)" if "encoder.ppr" in overridden else "",
    }
    fewest = math.floor(limit / need * revolutions * 1000) / 1000
    raise ScenarioError(
        f"simulation.carrier_revolutions = {show_value(revolutions)}{marks['rev']} x "
        f"encoder.ppr = {ppr}{marks['ppr']}: the record would need about "
        f"{need / 2**30:.4g} GiB ({revolutions * ppr:.4g} samples x {RECORD_OVERSAMPLE} "
        f"per line x {states} states x 8 B x {RECORD_ARRAYS} arrays), more "
        f"than {MEMORY_FRACTION:.0%} of this machine's {available / 2**30:.3g} GiB; at "
        f"this ppr at most {fewest:g} revolutions fit",
        source=source,
        key="simulation.carrier_revolutions",
    )
