"""From a recording to a checked pulse train and its IAS: the part ``ias``, ``diagnose`` and
``identify`` share.

:func:`process_pulses` checks the pulse train (missing, doubled and irregular pulses, gaps, the
pulses per revolution), optionally repairs it and removes the encoder's line-spacing error, and
computes the carrier IAS by the elapsed-time method. :func:`pulse_report_dict` is the quality
report as JSON data; :func:`minimum_pulses` the shortest record the gear orders allow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = [
    "ProcessedPulses",
    "gear_protected_orders",
    "minimum_pulses",
    "noise_of",
    "ppr_testable",
    "process_pulses",
    "pulse_report_dict",
    "read_with_ppr",
    "report_summary",
    "scenario_orders",
]

#: Indices listed per defect kind in the JSON report (the counts are always complete).
_LISTED = 100


@dataclass(frozen=True)
class ProcessedPulses:
    """A checked pulse train and its IAS.

    Attributes
    ----------
    recording : Recording
        As read.
    ppr : int
        Pulses per revolution used.
    report : PulseTrainReport
        The quality check (``report.times`` holds the repaired train when repaired).
    ias : EncoderIAS
        The IAS from the (repaired) train.
    line_error : LineSpacingError or None
        The removed line-spacing error.
    warnings : tuple of str
        Defects left in the data, one line each.
    encoder : EncoderCorrection or None
        The ``--encoder`` calibration applied (:mod:`.encoder_correction`).
    corrected_times : ndarray or None
        The edge times [s] after that correction.
    """

    recording: Any
    ppr: int
    report: Any
    ias: Any
    line_error: Any
    warnings: tuple[str, ...]
    encoder: Any = None
    corrected_times: Any = None

    def uncorrected_speed(self):
        """The IAS [rad/s] without the line-spacing correction (None when none was made)."""
        if self.line_error is None:
            return None
        from planetias.diagnostics import ias_from_pulse_times

        train = self.report.times if self.report.repaired else self.recording.counter_values[0]
        return ias_from_pulse_times(
            train, self.ppr, clock_hz=self.recording.counter_values[1]
        ).speed

    def report_dict(self) -> dict:
        """The quality report as plain JSON data (:func:`pulse_report_dict`)."""
        return pulse_report_dict(self.report, self.line_error, self.recording)


def gear_protected_orders(scenario, ppr: int) -> list[float]:
    """Integer orders the line-spacing correction must keep for this gear set [cycles/rev].

    Every excitation of the gear set repeats with the sun's rotation relative to the carrier,
    so its content sits at the harmonics of ``O_s - O_c`` (4 for Table 2; they include the
    abnormal and the mesh harmonics). Only integer orders are periodic in the line index and
    so affected by the correction.
    """
    import numpy as np

    base = scenario_orders(scenario)
    harmonics = base.sun_relative * np.arange(1, int(ppr // 2 / base.sun_relative) + 1)
    return [float(round(h)) for h in harmonics if abs(h - round(h)) < 1e-9]


def process_pulses(
    recording,
    ppr: int,
    *,
    repair: bool = False,
    remove_line_error: bool = False,
    protect_orders=(),
    min_pulses: int = 3,
    min_pulses_reason: str = "",
    encoder: str | None = None,
    first_line: int | None = None,
) -> ProcessedPulses:
    """Check, optionally repair and correct, and turn a recording into IAS.

    Parameters
    ----------
    recording : Recording
        From :func:`~planetias.scenarios.recordings.recording_io.read_recording`.
    ppr : int
        Pulses per revolution.
    repair : bool
        Fill missing and drop doubled pulses (``check_pulse_train(repair=True)``).
    remove_line_error : bool
        Remove the line-spacing error (needs three whole revolutions), keeping
        ``protect_orders``.
    protect_orders : sequence of float
        Orders the correction keeps [cycles/rev].
    min_pulses : int
        Fewest pulses accepted; ``min_pulses_reason`` says why in the message.
    encoder : str, optional
        A calibration file (``encoder-calibrate``) whose line errors are taken out of the
        edge times before the IAS (:func:`.encoder_correction.apply_encoder_calibration`);
        ``first_line`` is the line of the first pulse (default: the recording's).

    Raises
    ------
    ValueError
        Bad input, one line: too few pulses, gaps (lost data), pulse intervals that
        contradict ``ppr`` (content of a period that does not divide it; no such content
        leaves ``ppr`` unconfirmed, a note in the report, not an error).
    """
    from planetias.diagnostics import (
        check_pulse_train,
        estimate_line_spacing_error,
        ias_from_pulse_times,
        remove_line_spacing_error,
    )

    source = recording.source
    n = recording.n_pulses
    if n < max(min_pulses, 3):
        need = max(min_pulses, 3)
        why = f" ({min_pulses_reason})" if min_pulses_reason else ""
        raise ValueError(f"{source}: holds {n} pulses, fewer than the {need} needed{why}")
    values, clock = recording.counter_values
    _check_span(recording)
    report = check_pulse_train(values, ppr, clock_hz=clock, repair=repair)
    check = report.ppr_check
    if check.contradicted:
        raise ValueError(
            f"{source}: the pulse intervals repeat every {check.period} pulses, not every "
            f"ppr={ppr} (content of that period {check.strength:.3g} times the noise, none of "
            "ppr's own): the data contradict the pulses per revolution given"
        )
    if report.gap_intervals.size:
        k = int(report.gap_intervals[0])
        raise ValueError(
            f"{source}: {report.gap_intervals.size} gap(s) in the pulse train, the first after "
            f"pulse {k} (t = {recording.pulse_times[k]:.6g} s): lost data cannot be filled "
            "and the angles after it are unknown; cut the recording there"
        )
    warnings = []
    if report.irregular_intervals.size:
        warnings.append(
            f"{report.irregular_intervals.size} irregular interval(s), the first after pulse "
            f"{int(report.irregular_intervals[0])}: not repairable, left as they are"
        )
    defects = _repairable(report)
    if defects and not repair:
        warnings.append(f"{defects} left as they are (the IAS spikes there): --repair fixes them")
    train = report.times if repair else values
    correction = corrected = None
    if encoder is not None:
        if remove_line_error:
            raise ValueError("give --encoder or --remove-line-error, not both")
        from .encoder_correction import apply_encoder_calibration

        corrected, correction, notes = apply_encoder_calibration(
            encoder,
            train,
            clock,
            ppr,
            recording,
            first_line=first_line,
            gear_orders=protect_orders,
        )
        warnings.extend(notes)
        train, clock = corrected, None
    line_error = None
    if remove_line_error:
        try:
            line_error = estimate_line_spacing_error(
                train, ppr, clock_hz=clock, protect_orders=list(protect_orders)
            )
        except ValueError as error:
            raise ValueError(f"{source}: --remove-line-error: {error}") from None
        ias = remove_line_spacing_error(train, ppr, clock_hz=clock, estimate=line_error)
    else:
        ias = ias_from_pulse_times(train, ppr, clock_hz=clock)
    return ProcessedPulses(
        recording, ppr, report, ias, line_error, tuple(warnings), correction, corrected
    )


#: Most pulse intervals a record may span per pulse it holds (a time of 1e300 s in a
#: recording of seconds would make the pulse-train check allocate an array of its span).
_SPAN_PER_PULSE = 100


def _check_span(recording) -> None:
    """Refuse a recording whose times span far more intervals than it has pulses.

    Raises
    ------
    ValueError
        Naming the first and last time and the span, in median pulse intervals.
    """
    import numpy as np

    values, clock = recording.counter_values
    times = np.asarray(values, dtype=np.float64) / (clock or 1.0)
    times = times[np.isfinite(times)]
    if times.size < 3:
        return  # the pulse-train check reports it
    steps = np.diff(times)
    steps = steps[steps > 0]
    if not steps.size:
        return
    span = (times.max() - times.min()) / float(np.median(steps))
    limit = _SPAN_PER_PULSE * times.size + 10**6
    if not span <= limit:
        raise ValueError(
            f"{recording.source}: the pulse times run from {times.min():.6g} s to "
            f"{times.max():.6g} s, {span:.3g} median pulse intervals for {times.size} pulses "
            f"(at most {limit:.3g} are checked): a time is wrong; cut the recording there"
        )


def ppr_testable(n_pulses: int, ppr: int) -> bool:
    """Whether a record is long enough for ``check_pulse_train`` to test ``ppr``: two
    revolutions of intervals, ``2 ppr + 2`` pulses."""
    return n_pulses >= 2 * ppr + 2


def report_summary(report) -> str:
    """``report.summary()`` (which says what the data say about the PPR)."""
    return report.summary()


def _repairable(report) -> str:
    parts = []
    if report.missing_intervals.size:
        parts.append(
            f"{int(report.missing_counts.sum())} missing pulse(s) in "
            f"{report.missing_intervals.size} interval(s), the first after pulse "
            f"{int(report.missing_intervals[0])}"
        )
    if report.doubled_indices.size:
        parts.append(
            f"{report.doubled_indices.size} doubled pulse(s), the first at pulse "
            f"{int(report.doubled_indices[0])}"
        )
    return " and ".join(parts)


def pulse_report_dict(report, line_error=None, recording=None) -> dict:
    """A ``PulseTrainReport`` (and the line-spacing correction) as plain JSON data.

    Index lists hold at most the first 100 entries; the ``*_count`` keys are complete.
    """
    import numpy as np

    def listed(idx) -> list[int]:
        return [int(i) for i in idx[:_LISTED]]

    speeds = report.revolution_speed
    out = {
        "ok": bool(report.ok),
        "n_pulses": report.n_pulses,
        "ppr": report.ppr,
        "missing_intervals": listed(report.missing_intervals),
        "missing_intervals_count": int(report.missing_intervals.size),
        "missing_pulses_count": int(report.missing_counts.sum()),
        "doubled_pulses": listed(report.doubled_indices),
        "doubled_pulses_count": int(report.doubled_indices.size),
        "gaps": listed(report.gap_intervals),
        "gaps_count": int(report.gap_intervals.size),
        "irregular_intervals": listed(report.irregular_intervals),
        "irregular_intervals_count": int(report.irregular_intervals.size),
        "whole_revolutions": int(speeds.size),
        "mean_revolution_speed_rad_per_s": float(speeds.mean()) if speeds.size else None,
        "speed_drift_percent": (
            float(report.speed_drift_percent) if np.isfinite(report.speed_drift_percent) else None
        ),
        "suggested_ppr": report.suggested_ppr,
        "ppr_checked": report.ppr_check.status != "untested",
        "ppr_check": report.ppr_check.status,
        "ppr_strength": (
            float(report.ppr_check.strength) if np.isfinite(report.ppr_check.strength) else None
        ),
        "timestamp_resolution_s": float(report.ppr_check.resolution_s),
        "repaired": bool(report.repaired),
        "removed_pulses_count": int(report.removed_indices.size),
        "inserted_pulses_count": int(report.inserted_positions.size),
        "summary": report_summary(report),
    }
    if recording is not None:
        out["source"] = recording.source
        out["clock_hz"] = recording.clock_frequency
    out["line_spacing_error"] = (
        None
        if line_error is None
        else {
            "removed": True,
            "rms_percent": line_error.rms_percent,
            "revolutions_averaged": line_error.n_revolutions,
            "protected_orders_count": int(line_error.protected_orders.size),
        }
    )
    return out


def read_with_ppr(
    path: str,
    ppr: int | None,
    default_ppr: int | None = None,
    channel: str | None = None,
    clock_hz: float | None = None,
):
    """Read a recording (``channel`` as ``--channel``, ``clock_hz`` as ``--clock-hz``) and
    settle its PPR: the file's, else ``ppr`` (which must agree with the file's), else
    ``default_ppr``.

    Raises
    ------
    ValueError
        No PPR from any of them, or a file that cannot be read.
    """
    from ..recordings.recording_io import read_recording

    recording = read_recording(path, ppr=ppr, channel=channel, clock_hz=clock_hz)
    chosen = recording.ppr if recording.ppr is not None else default_ppr
    if chosen is None:
        raise ValueError(
            f"{path}: the recording does not say its pulses per revolution: give --ppr N"
        )
    return recording, chosen


def minimum_pulses(orders, ppr: int) -> tuple[int, str]:
    """Fewest pulses the gear orders need, and why: one abnormal period in whole samples.

    The abnormal lines are read on bins, which needs whole periods of ``O_as`` and ``O_m`` in
    whole samples: ``ppr / O_as`` samples when that is an integer, else their common period
    (625 samples = 3 abnormal periods for Table 2 at 2500 PPR, 2500 / 12 not being whole).

    Parameters
    ----------
    orders : CharacteristicOrders
        The gear set's orders (``sun_fault`` is ``O_as``, ``mesh`` is ``O_m``).
    ppr : int
        Pulses per revolution.
    """
    from planetias.diagnostics import periods_length

    length = periods_length([orders.sun_fault, orders.mesh], ppr)
    if length is None:  # orders that are no close fraction: one abnormal period at least
        length = math.ceil(ppr / orders.sun_fault)
    periods = length * orders.sun_fault / ppr
    return length + 1, (
        f"one abnormal period (order {orders.sun_fault:g}) in whole samples with the mesh "
        f"order {orders.mesh:g}: {length} intervals = {periods:g} abnormal period(s) at "
        f"ppr={ppr}"
    )


def scenario_orders(scenario):
    """The characteristic orders of a scenario's gear set (Table 2)."""
    from planetias.model.orders import characteristic_orders

    g = scenario.gearset
    return characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)


def noise_of(processed: ProcessedPulses, protect_orders=()):
    """The IAS noise by kind (white, fixed in angle, drift) of a processed recording
    (:func:`~planetias.diagnostics.noise_by_kind`): of its edges as ``--encoder`` corrected
    them, unless the calibration left the gear orders alone; None for fewer than two
    revolutions."""
    from planetias.diagnostics import noise_by_kind

    values, clock = processed.recording.counter_values
    train = processed.report.times if processed.report.repaired else values
    if processed.corrected_times is not None and processed.encoder.calibration.separated:
        # a calibration that left the gear orders alone left the pattern whole there: what
        # the uncorrected neighbours of a gear order show is what it holds
        train, clock = processed.corrected_times, None
    if len(train) < 2 * processed.ppr + 1:
        return None
    return noise_by_kind(train, processed.ppr, clock_hz=clock, protect_orders=protect_orders)
