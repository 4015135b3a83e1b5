"""The JSON documents of a diagnosis and an identification (``summary.json``,
``identification.json``, and what ``--json`` prints)."""

from __future__ import annotations

import math
from typing import Any

__all__ = [
    "ECCENTRICITY_SIZES",
    "SPEED_TOLERANCE",
    "diagnosis_document",
    "diagnosis_summary",
    "identification_document",
]

#: The eccentricity's size in an identification document: Eq. 14's depth [-] or the sun's
#: offset [um] (the estimates of ``planetias.estimation.eccentricity_mechanism.MECHANISMS``,
#: named here so that importing the face loads no CasADi; a test compares the two).
ECCENTRICITY_SIZES = ("eccentricity_depth", "eccentricity_offset_um")

#: Relative difference of the recording's mean speed from the scenario's that earns a caveat.
SPEED_TOLERANCE = 0.05


def _finite(value):
    if value is None or isinstance(value, str):
        return None
    return float(value) if math.isfinite(value) else None


def diagnosis_document(scenario, orders, processed, carrier, speed, ppr: int, check, notes) -> dict:
    """What ``planetias diagnose`` reports (plain JSON data).

    Parameters
    ----------
    scenario : Scenario
    orders : CharacteristicOrders
        The gear set's orders [cycles/carrier revolution].
    processed : ProcessedPulses or None
        The pulse train (None when IAS samples were given).
    carrier : CarrierDiagnosis
    speed : ndarray
        The analysed IAS [rad/s].
    ppr : int
    check : GearOrdersCheck or None
        Whether the recording's lines are the scenario's gear set's; a mismatch withholds
        the verdict (``inconclusive``, the chain's own in ``verdict_withheld``).
    notes : list of str
        What the recording's metadata said that may differ from the scenario.
    """
    from planetias.scenarios.jsondata import jsonable

    a, v = carrier.analysis, carrier.verdict
    mean_speed = float(speed.mean())
    expected = scenario.parameters.operating.input_speed / orders.sun  # carrier speed
    caveats = [] if processed is None else list(processed.warnings)
    if abs(mean_speed / expected - 1) > SPEED_TOLERANCE:
        off = 100 * (mean_speed / expected - 1)
        caveats.append(
            f"mean carrier speed {mean_speed:.4g} rad/s is {off:+.1f} % off the scenario's "
            f"{expected:.4g} rad/s (another operating point, or ppr={ppr} wrong: "
            f"ppr={ppr * mean_speed / expected:.0f} would match)"
        )
    doc: dict[str, Any] = {
        "recording": "<IAS samples>" if processed is None else processed.recording.source,
        "scenario": scenario.name,
        "ppr": ppr,
        "pulses": None if processed is None else processed.recording.n_pulses,
        "samples_used": carrier.n_used,
        "revolutions_used": carrier.n_used / ppr,
        "mean_speed_rad_per_s": mean_speed,
        "scenario_carrier_speed_rad_per_s": expected,
        "abnormal_order": carrier.abnormal_order,
        "mesh_order": carrier.mesh_order,
        "kurtosis_raw": float(a.kurtosis_raw),
        "kurtosis_reconstructed": float(a.kurtosis_reconstructed),
        "ser": [_finite(float(s)) for s in a.ser.values],
        "ser_harmonics": list(a.ser.harmonics),
        "ser_sidebands_per_side": a.ser.n_sidebands,
        "reconstruction_method": a.reconstruction.method,
        "indicators": carrier.indicators,
        "verdict": v.label,
        "verdict_reason": v.reason,
        "verdict_evidence": jsonable(v.evidence),
        **_location_fields(carrier.location),
        "caveats": caveats,
        "notes": list(notes),
        "pulse_report": None if processed is None else processed.report_dict(),
        "gear_orders_check": None if check is None else jsonable(check),
    }
    if check is not None and check.consistent is False:
        # the chain's numbers stand; the verdict does not: the orders it read are another
        # gear set's
        doc["verdict_withheld"] = doc["verdict"]
        doc["verdict"] = "inconclusive"
        doc["fault_location_withheld"] = doc["fault_location"]
        doc["fault_location"] = None
        doc["verdict_reason"] = f"the recording does not match the scenario: {check.reason}"
    return doc


def _location_fields(location) -> dict:
    """``fault_location`` (sun, planet, ring or None), the others with evidence of their
    own, the reason, and each location's chain (order, kurtosis, rms, SER)."""
    from planetias.scenarios.jsondata import jsonable

    if location is None:
        return {"fault_location": None, "fault_locations": [], "locations": {}}
    return {
        "fault_location": location.location,
        "fault_locations": list(location.locations),
        "fault_location_reason": location.reason,
        "locations_skipped": dict(location.skipped),
        "locations": {where: jsonable(item.to_dict()) for where, item in location.evidence.items()},
    }


def identification_document(result, recording_source: str, scenario_name: str) -> dict:
    """``identification.json``: the result's summary with where it came from."""
    out = result.summary()
    tooth = out.pop("fault_tooth")
    out["recording_quality"] = out.pop("recording", None)
    return {
        "recording": recording_source,
        "scenario": scenario_name,
        "verdict": out.pop("verdict"),
        "tooth_stiffness_loss": out.pop("tooth_stiffness_loss"),
        "eccentricity_model": out.pop("eccentricity_model"),
        **{k: out.pop(k) for k in ECCENTRICITY_SIZES if k in out},
        "eccentricity_phase_deg": out.pop("eccentricity_phase_deg"),
        "fault_tooth": tooth["value"] if tooth["value"] is None else int(tooth["value"]),
        "fault_tooth_detail": tooth,
        **out,
    }


def diagnosis_summary(doc: dict) -> dict:
    """The row-sized part of a diagnosis document (batch and sweep tables): verdict, reason,
    kurtosis, SER and the TSA indicators, non-finite numbers as None."""
    return {
        "verdict": doc["verdict"],
        "reason": doc["verdict_reason"],
        "kurtosis_raw": _finite(doc["kurtosis_raw"]),
        "kurtosis_reconstructed": _finite(doc["kurtosis_reconstructed"]),
        "ser": [_finite(v) for v in doc["ser"]],
        "indicators": {
            k: v if isinstance(v, int) and not isinstance(v, bool) else _finite(v)
            for k, v in doc["indicators"].items()
        },
    }
