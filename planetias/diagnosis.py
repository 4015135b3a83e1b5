"""The paper's chain and a verdict on a recording or on IAS samples (:func:`diagnose`)."""

from __future__ import annotations

import logging

import numpy as np

from .documents import diagnosis_document
from .inputs import characteristic_orders, load_scenario, room_recording, settled_ppr
from .results import Diagnosis

__all__ = ["diagnose"]

log = logging.getLogger(__name__)


def diagnose(
    recording_or_ias,
    scenario,
    *,
    ppr: int | None = None,
    channel: str | None = None,
    clock_hz: float | None = None,
    repair: bool = False,
    remove_line_error: bool = False,
    encoder=None,
    quiet: bool = True,
) -> Diagnosis:
    """The paper's chain and a verdict: kurtosis (Table 3), SER (Table 4), TSA indicators,
    and the chain at each location's abnormal orders (sun, planet, ring) with the location
    its evidence points to (:mod:`planetias.diagnostics.fault_location`).

    Parameters
    ----------
    recording_or_ias : Recording, path or array_like
        A recording, or carrier IAS samples [rad/s] on the encoder's equal-angle grid.
    scenario : Scenario, str or path
        Its gear set gives the orders; its encoder the PPR when nothing else does.
    ppr : int, optional
        Pulses (samples) per revolution.
    channel : str, optional
        The file's encoder channel, for a path (:func:`read_recording`).
    clock_hz : float, optional
        The counter's clock [Hz] of a file of ticks that does not say it, for a path.
    repair, remove_line_error : bool
        Fill missing and drop doubled pulses; remove the encoder's line-spacing error
        estimated from the record itself.
    encoder : path, optional
        A calibration file of ``planetias encoder-calibrate``: its line errors are taken out
        of the edge times first (its PPR must be the recording's).
    quiet : bool
        No progress on stderr.
    """
    from planetias.diagnostics import diagnose_carrier_ias
    from planetias.infrastructure.progress import step
    from planetias.scenarios.pulses.pulse_pipeline import (
        gear_protected_orders,
        minimum_pulses,
        process_pulses,
    )
    from planetias.scenarios.recordings.recording_checks import check_metadata, check_orders

    scenario = load_scenario(scenario)
    orders = characteristic_orders(scenario)
    processed = None
    notes: list[str] = []
    if isinstance(recording_or_ias, np.ndarray | list | tuple):
        speed = np.asarray(recording_or_ias, dtype=float)
        spr = int(scenario.encoder.ppr if ppr is None else ppr)
        if speed.ndim != 1 or speed.size < spr or not np.all(np.isfinite(speed)):
            raise ValueError(
                f"IAS of shape {speed.shape}: give at least one revolution ({spr} samples) "
                "of finite speeds [rad/s]"
            )
        angle = np.arange(speed.size) * 2 * np.pi / spr
        uncorrected = None
    else:
        data = room_recording(
            recording_or_ias, channel, ppr, clock_hz, what="a path or IAS samples"
        )
        spr = settled_ppr(data, ppr, scenario)
        notes = check_metadata(data, scenario)
        need, why = minimum_pulses(orders, spr)
        protect = gear_protected_orders(scenario, spr) if remove_line_error else ()
        with step("checking the pulse train", quiet=quiet):
            processed = process_pulses(
                data,
                spr,
                repair=repair,
                remove_line_error=remove_line_error,
                protect_orders=protect,
                min_pulses=need,
                min_pulses_reason=why,
                encoder=None if encoder is None else str(encoder),
            )
        speed, angle = processed.ias.speed, processed.ias.angle
        uncorrected = processed.uncorrected_speed()
    log.info("diagnosing %d IAS samples at %d per revolution", speed.size, spr)
    with step("analysing the IAS", quiet=quiet):
        carrier = diagnose_carrier_ias(
            speed,
            spr,
            orders.sun_fault,
            orders.mesh,
            orders.sun_relative,
            uncorrected=uncorrected,
            location_orders={
                "sun": orders.sun_fault,
                "planet": orders.planet_fault,
                "ring": orders.ring_fault,
            },
        )
        check = None
        if speed.size / spr * orders.sun_relative >= 4.0:  # four sun revolutions
            check = check_orders(speed, scenario, spr)
    document = diagnosis_document(scenario, orders, processed, carrier, speed, spr, check, notes)
    return Diagnosis(document["verdict"], document, carrier, angle, speed, orders, processed)
