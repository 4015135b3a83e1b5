"""Is this recording of the gear set this scenario describes? Checked before any fit.

Two sources: what the recording says of itself (``planetias record`` writes the scenario's
name, tooth counts, planets and PPR into its metadata; a rig's file may say some of them),
and what its data say (:func:`planetias.diagnostics.check_gear_orders`: the sharp lines of a
carrier IAS sit on the harmonics of ``Z_r/Z_s``). Tooth counts that differ are bad input
(exit 2, both named); data that disagree stop ``identify`` (exit 2) and make ``diagnose``
withhold its verdict (``inconclusive``).
"""

from __future__ import annotations

__all__ = ["GEARSET_METADATA_KEYS", "check_metadata", "check_orders", "gearset_metadata"]

GEARSET_METADATA_KEYS = ("sun_teeth", "planet_teeth", "ring_teeth", "planets")
"""Keys of a recording's ``gearset`` metadata."""


def gearset_metadata(scenario) -> dict:
    """What ``planetias record`` writes about the gear set into a recording's metadata."""
    g = scenario.gearset
    return {
        "sun_teeth": g.sun_teeth,
        "planet_teeth": g.planet_teeth,
        "ring_teeth": g.ring_teeth,
        "planets": g.planets,
    }


def check_metadata(recording, scenario) -> list[str]:
    """Compare a recording's own metadata with the scenario; notes for what may differ.

    Raises
    ------
    ValueError
        The recording names tooth counts or a planet count other than the scenario's.
    """
    meta = recording.metadata or {}
    notes = []
    said = meta.get("gearset")
    if isinstance(said, dict):
        ours = gearset_metadata(scenario)
        differ = [
            f"{key} {said[key]!r} (the scenario: {ours[key]})"
            for key in GEARSET_METADATA_KEYS
            if key in said and said[key] != ours[key]
        ]
        if differ:
            raise ValueError(
                f"{recording.source}: the recording was made on another gear set than "
                f"{scenario.name}'s: {', '.join(differ)}; give the scenario of the gearbox "
                "recorded"
            )
    name = meta.get("scenario")
    if isinstance(name, str) and name and name != scenario.name:
        notes.append(
            f"the recording names scenario {name!r}, the command {scenario.name!r} (same gear "
            "set; its condition and operating point may differ, which is what is identified)"
        )
    return notes


def check_orders(speed, scenario, ppr: int):
    """:func:`planetias.diagnostics.check_gear_orders` with the scenario's orders, a planet
    tooth's and a ring tooth's fault orders among the gear set's."""
    from planetias.diagnostics import check_gear_orders

    g = scenario.gearset
    lines = ppr * g.sun_teeth / g.ring_teeth
    period = round(lines) if abs(lines - round(lines)) < 1e-9 else None
    faults = (g.ring_teeth / g.planet_teeth, float(g.planets))
    return check_gear_orders(
        speed, ppr, g.ring_teeth / g.sun_teeth, lines_per_period=period, fault_orders=faults
    )
