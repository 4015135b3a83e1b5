"""Which gear an identified fault is on: the diagnostics' location chains beside the fit.

The identification fits a sun tooth fault and an eccentricity over the sun's excitation
period (a quarter carrier turn on Table 1's set), and a ring tooth's fault over the ring's,
a carrier turn (:mod:`planetias.estimation.ring_candidates`); the selected candidate's gear
is the result's ``fault_gear``. A planet tooth's fault repeats every ``Z_p/Z_r`` carrier turns
(31/84 on Table 1; 19,375 lines for a whole number of them) and is not among the candidates:
averaged over the sun's or the ring's period its lines leave the fit altogether (they land in
the period scatter, which the fit takes for noise, and a planet fault reads ``healthy``). So
the record's own evidence is asked as well which gear it points to: the paper's chain at each
location's abnormal order (:func:`planetias.diagnostics.fault_location.locate_fault`, as
``diagnose`` runs it).

Where the fit names a gear, that gear stands, with its estimates, and the chains are reported
beside it. Where the chains name the planet, or the ring when the ring's candidates were not
fitted, the verdict is a ``localized fault`` at that gear and the fit's numbers are withheld
(kept under ``sun_model_fit``): its model cannot hold the fault, so its loss, tooth and
eccentricity are not estimates of it (docs/validation.md section 10.7).
"""

from __future__ import annotations

import logging

__all__ = ["GEARS_THE_FIT_HOLDS", "locate_identified_fault"]

log = logging.getLogger(__name__)

#: The fault locations the identification's candidates may fit (the ring's and the planet's
#: where the result's notes say they were fitted).
GEARS_THE_FIT_HOLDS = ("sun", "ring", "planet")

#: The estimates of the sun-fault model, withheld when the fault is on another gear.
_SUN_MODEL_FIELDS = (
    "tooth_stiffness_loss",
    "eccentricity_depth",
    "eccentricity_offset_um",
    "eccentricity_phase_deg",
    "fault_tooth",
    "fault_tooth_detail",
)


def locate_identified_fault(doc: dict, prepared) -> dict:
    """The identification document with the fault's gear (``fault_location``).

    Parameters
    ----------
    doc : dict
        ``identification.json`` of the fit (changed in place and returned).
    prepared : PreparedIdentification
        The recording as prepared for the fit (its contiguous IAS is read).

    Returns
    -------
    dict
        ``doc`` with ``fault_location`` (``sun``, ``planet``, ``ring`` or None),
        ``fault_planet`` (None: a symmetric carrier cannot tell the planets apart),
        ``fault_location_reason`` and ``locations`` (each location's chain); for a planet or
        ring: ``verdict`` ``localized fault``, the fit's own verdict as ``fit_verdict`` and
        its condition's estimates under ``sun_model_fit``, the estimates set to not
        identified.
    """
    location = _location(prepared)
    fit_verdict = doc["verdict"]
    where = None if location is None else location.location
    doc["fault_planet"] = None
    fitted = doc.get("fault_gear")
    notes = doc.get("identification_notes", {})
    holds = tuple(doc.get("gears_fitted", ("sun",)))
    if fitted == "planet" and notes.get("fault_planet") is not None:
        doc["fault_planet"] = int(notes["fault_planet"])
    elif fitted == "planet":
        doc["fault_planet_note"] = (
            "on identical, equally spaced planets the carrier's IAS cannot tell which planet "
            "is faulty"
        )
    if fitted is not None or where is None or where in holds:
        faulty = fit_verdict in ("localized fault", "both")
        gear = fitted or ("sun" if faulty else None)
        doc["fault_location"] = gear if faulty else None
        doc["fault_location_reason"] = (
            f"the identified {gear} tooth fault" if faulty else "no fault identified"
        ) + ("" if location is None else f"; the location chains: {location.reason}")
        doc["locations"] = {} if location is None else _evidence(location)
        return doc
    note = (
        f"a {where} tooth fault: the identification fits a sun tooth fault and an eccentricity "
        f"only, so its loss is not identified (the {where}'s location chain: "
        f"{location.reason})"
    )
    doc["fit_verdict"] = fit_verdict
    doc["sun_model_fit"] = {k: doc[k] for k in _SUN_MODEL_FIELDS if k in doc}
    for key in ("tooth_stiffness_loss", "eccentricity_depth", "eccentricity_offset_um"):
        if key in doc:
            doc[key] = _not_identified(doc[key], note)
    doc["eccentricity_phase_deg"] = _not_identified(doc["eccentricity_phase_deg"], note)
    doc["fault_tooth"] = None
    doc["fault_tooth_detail"] = _not_identified(doc["fault_tooth_detail"], note)
    doc["verdict"] = "localized fault"
    doc["fault_location"] = where
    doc["fault_location_reason"] = location.reason
    doc["locations"] = _evidence(location)
    if where == "planet":
        doc["fault_planet_note"] = (
            "which planet is not identified (its loss, tooth and planet need the fit over the "
            "planet's excitation period); on identical, equally spaced planets the carrier's "
            "IAS cannot tell them apart"
        )
    doc["notes"] = [*doc.get("notes", []), note]
    return doc


def _not_identified(entry, note: str) -> dict:
    out = dict(entry) if isinstance(entry, dict) else {}
    out.update(value=None, std=None, ci95=None, note=note)
    return out


def _evidence(location) -> dict:
    from planetias.scenarios.jsondata import jsonable

    return {where: jsonable(item.to_dict()) for where, item in location.evidence.items()}


def _location(prepared):
    """The location chains on the prepared recording's IAS, or None where it cannot be run
    (IAS given without a pulse train, a record too short for the chains)."""
    from planetias.diagnostics.fault_location import locate_fault
    from planetias.inputs import characteristic_orders

    processed = prepared.processed
    if processed is None:
        return None
    orders = characteristic_orders(prepared.scenario)
    try:
        return locate_fault(
            processed.ias.speed,
            prepared.ppr,
            {"sun": orders.sun_fault, "planet": orders.planet_fault, "ring": orders.ring_fault},
            orders.mesh,
            orders.sun_relative,
            uncorrected=processed.uncorrected_speed(),
        )
    except ValueError as error:  # too short for a chain: the fit's verdict stands alone
        log.info("the fault's location is not checked: %s", error)
        return None
