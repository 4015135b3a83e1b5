"""``planetias record`` and ``planetias ias``: encoder recordings from a scenario, and back to IAS.

``record SCENARIO --out FILE`` simulates the scenario and writes what the carrier encoder would
have recorded (the rising-edge time of every line crossing, with the scenario's encoder
artefacts, seeded) as CSV, NPZ or HDF5 by the suffix of FILE, and ``FILE.truth.json`` beside it
with what was simulated. ``ias RECORDING --out FILE`` turns a recording into the IAS on the
encoder's equal-angle grid (elapsed-time method) after a quality check of the pulse train.

:func:`process_pulses` is the part ``ias``, ``diagnose``, ``identify`` and ``encoder-calibrate``
run: read, check, optionally repair, remove the line-spacing error or take a calibration's line
errors out of the edge times (``--encoder``, :mod:`.encoder_correction`), and compute the IAS.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np

from .command_support import (
    CommandFailed,
    UsageError,
    add_command,
    check_output_file,
    emit_json,
    format_mapping,
    load_from_args,
    positive_int,
    scenario_inputs,
)

__all__ = [
    "ProcessedPulses",
    "gear_protected_orders",
    "minimum_pulses",
    "periods_length",
    "process_pulses",
    "pulse_report_dict",
    "register",
    "scenario_orders",
    "truth_document",
]

#: Indices listed per defect kind in the JSON report (the counts are always complete).
_LISTED = 100

#: Lines simulated beyond R revolutions by ``record``: one more interval, and both end pulses
#: dropped.
_END_LINES = 3

#: Samples per encoder line simulated by ``record``. Edges found on the Hermite interpolant of
#: one sample a line are off by 2.0e-4 rad/s rms of IAS on the paper's faulty set (7 % of the
#: benchmark's noise), which biased an identified load by about 0.1 N m (2 standard
#: deviations); at 4 samples a line it is 9.2e-6 rad/s (2 samples: 4.1e-5), measured against
#: crossings on a 32-times finer integration. A noise-free recording at 4 samples a line sat
#: 1.4e-5 rad/s rms from the identification's model at the truth, 1.7e-6 at 16 samples and
#: 1.5e-6 at 32 (then the identification's own first-order crossings dominate); 16 costs no
#: measurable time more on a 10-revolution record (one excitation period is integrated).
_OVERSAMPLE = 16


def register(subparsers: Any) -> None:
    """Add the ``record`` and ``ias`` commands."""
    parser = add_command(
        subparsers,
        "record",
        record_command,
        help="simulate a scenario and write its encoder recording (CSV, NPZ, HDF5, MAT, TDMS, WAV)",
        description="Simulate SCENARIO and write the carrier encoder's rising-edge times, with "
        "the scenario's encoder artefacts (line-spacing error, timing jitter, IAS noise, "
        "counter quantization; seeded), to FILE in the format of --format or of its suffix "
        "(.csv, .npz, .h5, .hdf5, .mat, .tdms, .wav), and FILE.truth.json beside it with the "
        "simulated condition, operating point, encoder settings and seed. A record of R carrier "
        "revolutions holds R*PPR + 1 pulses. With --sample-rate (always for .wav) the file "
        "holds the encoder's A, B and Z channels as a DAQ would have sampled them (the index Z "
        "at line 0) instead of the edge times.",
    )
    parser.add_argument("--out", metavar="FILE", required=True, help="recording to write")
    parser.add_argument(
        "--seed",
        type=int,
        metavar="N",
        help="seed of the noise, jitter and quantization (default: the scenario's "
        "encoder.seed); the line pattern is the encoder's own (encoder.line_pattern_seed or "
        "encoder.line_error_file), the same for every seed",
    )
    parser.add_argument(
        "--format",
        choices=sorted(FORMAT_CHOICES),
        help="file format (default: from the suffix of FILE: .csv .npz .h5 .hdf5 .mat .tdms "
        ".wav); mat73 is MATLAB's HDF5-based v7.3",
    )
    parser.add_argument(
        "--sample-rate",
        type=float,
        metavar="HZ",
        help="write the encoder's A/B/Z channels as a DAQ sampling at HZ would have recorded "
        "them, instead of edge times (default for wav: 2e6)",
    )
    parser.add_argument(
        "--signal",
        choices=("ttl", "sine"),
        default="ttl",
        help="sampled channels: a 0-1 V TTL square wave or a 1 Vpp sine (default ttl)",
    )
    parser.add_argument(
        "--noise",
        type=float,
        default=0.0,
        metavar="FRACTION",
        help="sampled channels: rms white noise as a fraction of the amplitude (0.5 V)",
    )
    parser.add_argument(
        "--rise-time",
        type=float,
        default=0.0,
        metavar="S",
        help="sampled TTL channels: duration of each edge's ramp [s] (default 0: a step)",
    )
    parser = add_command(
        subparsers,
        "ias",
        ias_command,
        scenario=False,
        help="turn an encoder recording into IAS, with a pulse-train quality report",
        description="Read RECORDING (CSV, NPZ, HDF5, MATLAB, TDMS or WAV, recognised from its "
        "content; edge times, counter ticks or sampled channels, see --channel), report "
        "missing and doubled pulses, gaps, speed drift and the pulses per revolution found "
        "(on stderr and in the output), and write the carrier IAS on the equal-angle grid by "
        "the elapsed-time method to FILE (.npz: carrier_angle_rad, time_s, ias_rad_per_s, "
        "report as JSON; .csv: the same columns, the report in a comment line).",
    )
    parser.add_argument("recording", metavar="RECORDING", help="encoder recording to read")
    add_pulse_options(parser)
    parser.add_argument("--out", metavar="FILE", required=True, help="IAS file (.npz or .csv)")
    parser.add_argument(
        "--scenario",
        metavar="SCENARIO",
        help="scenario whose gear orders --remove-line-error keeps (and whose abnormal "
        "period sets the shortest recording)",
    )
    parser.add_argument(
        "--protect-orders",
        metavar="LIST",
        help="comma-separated orders [cycles/rev] that --remove-line-error keeps, instead of "
        "a scenario's",
    )


#: ``record --format`` names.
FORMAT_CHOICES = ("csv", "npz", "h5", "hdf5", "mat", "mat73", "tdms", "wav")

#: ``record``'s sample rate for a WAV file when ``--sample-rate`` is not given [Hz].
_WAV_SAMPLE_RATE = 2e6


def add_pulse_options(parser) -> None:
    """``--ppr``, ``--channel``, ``--repair`` and ``--remove-line-error`` (shared with
    ``diagnose`` and ``identify``)."""
    parser.add_argument(
        "--channel",
        metavar="NAME|INDEX",
        help="the file's channel holding the encoder (a name or 0-based index); A,B[,Z] for "
        "sampled quadrature channels with an optional index, which fixes the line of the "
        "first pulse (default: pulse_times_s or ticks, else channels named A, B, Z)",
    )
    parser.add_argument(
        "--ppr",
        type=positive_int,
        metavar="N",
        help="encoder pulses per revolution (must agree with the file's, if it says)",
    )
    parser.add_argument(
        "--repair",
        action="store_true",
        help="fill missing pulses and drop doubled ones where that can be done (reported "
        "either way)",
    )
    parser.add_argument(
        "--remove-line-error",
        action="store_true",
        help="estimate the encoder's line-spacing error over whole revolutions and remove it "
        "(needs 3 revolutions; keeps the gear orders)",
    )
    parser.add_argument(
        "--encoder",
        metavar="FILE.json",
        help="take the line errors of this calibration (planetias encoder-calibrate) out of "
        "the edge times before the IAS (its ppr must be the recording's)",
    )


# -- shared pipeline ------------------------------------------------------------------------------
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
        From :func:`~planetias.scenarios.recording_io.read_recording`.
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
        Bad input, one line: too few pulses, gaps (lost data), pulses that repeat with
        another period than ``ppr``.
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
    if not ppr_testable(n, ppr):
        # check_pulse_train returns its best lag even when ppr lies beyond the lags it searches
        # (up to half the record), where the gear's own period (a quarter turn for Table 2)
        # wins: such a suggestion says nothing about ppr.
        report = dataclasses.replace(report, suggested_ppr=None, ppr_correlation=float("nan"))
    elif report.suggested_ppr is not None and report.suggested_ppr != ppr:
        raise ValueError(
            f"{source}: the pulse intervals repeat every {report.suggested_ppr} pulses, not "
            f"every ppr={ppr} (correlation {report.ppr_correlation:.2f}): the pulses per "
            "revolution found disagree with ppr"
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
    """Whether a record is long enough for ``check_pulse_train`` to test ``ppr``: its lag
    search reaches half the record, so ``2 ppr + 2`` pulses."""
    return n_pulses >= 2 * ppr + 2


def report_summary(report) -> str:
    """``report.summary()``, saying when the record was too short to test the PPR."""
    text = report.summary()
    if ppr_testable(report.n_pulses, report.ppr):
        return text
    return (
        f"{text}\n  ppr not checked: {report.n_pulses} pulses, {2 * report.ppr + 2} needed to "
        "test a once-per-revolution signature"
    )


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
        "ppr_checked": ppr_testable(report.n_pulses, report.ppr),
        "ppr_correlation": (
            float(report.ppr_correlation) if np.isfinite(report.ppr_correlation) else None
        ),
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


def say_report(processed: ProcessedPulses, quiet: bool) -> None:
    """The quality report on stderr (unless quiet) and every warning (always)."""
    if not quiet:
        print(report_summary(processed.report), file=sys.stderr)
        if processed.encoder is not None:
            c = processed.encoder.calibration
            print(
                f"  line errors of {processed.encoder.path} taken out ({c.method}, "
                f"{c.pattern_rms * 1e6:.3g} urad rms, first line {processed.encoder.first_line})",
                file=sys.stderr,
            )
        if processed.line_error is not None:
            e = processed.line_error
            print(
                f"  line-spacing error removed: {e.rms_percent:.3g} % rms over "
                f"{e.n_revolutions} revolutions ({e.protected_orders.size} gear orders kept)",
                file=sys.stderr,
            )
    for warning in processed.warnings:
        print(f"planetias: warning: {processed.recording.source}: {warning}", file=sys.stderr)


def read_for_command(
    path: str, ppr: int | None, default_ppr: int | None = None, channel: str | None = None
):
    """Read a recording (``--channel``) and settle its PPR (the file's, ``--ppr``, else
    ``default_ppr``)."""
    from .recording_io import read_recording

    recording = read_recording(path, ppr=ppr, channel=channel)
    chosen = recording.ppr if recording.ppr is not None else default_ppr
    if chosen is None:
        raise ValueError(
            f"{path}: the recording does not say its pulses per revolution: give --ppr N"
        )
    return recording, chosen


# -- record ---------------------------------------------------------------------------------
def truth_document(
    scenario, seed: int, recording, out: Path, revolutions: float, fmt: str | None = None
) -> dict:
    """What ``FILE.truth.json`` says about a simulated recording (plain JSON data)."""
    from planetias import __version__

    p = scenario.parameters
    fault, ecc = p.condition.sun_fault, p.condition.sun_eccentricity
    g = p.gearset
    orders = scenario_orders(scenario)
    ratio = 1.0 + g.ring_teeth / g.sun_teeth
    e = scenario.encoder
    return {
        "scenario": scenario.name,
        "source": scenario.source,
        "overrides": list(scenario.overrides),
        "condition": {
            "label": p.condition.label,
            "sun_fault": None
            if fault is None
            else {
                "tooth": fault.tooth,
                "kind": fault.kind,
                "stiffness_loss": fault.stiffness_loss,
            },
            "sun_eccentricity": None
            if ecc is None
            else {
                "model": ecc.model,
                "depth": ecc.depth,
                "phase_deg": math.degrees(ecc.phase),
                "eccentricity_um": ecc.eccentricity * 1e6,
            },
        },
        "operating": {
            "input_speed_rpm": p.operating.input_speed * 60 / (2 * math.pi),
            "load_torque_Nm": p.operating.load_torque,
            "carrier_speed_rad_per_s": p.operating.input_speed / ratio,
        },
        "torque_balance": p.options.torque_balance,
        "orders": {
            "abnormal": orders.sun_fault,
            "mesh": orders.mesh,
            "sun_relative": orders.sun_relative,
        },
        "encoder": {
            "ppr": e.ppr,
            "counter_clock_Hz": e.counter_clock_Hz,
            "line_error_rms_rad": e.line_error_rms_rad,
            "timing_jitter_s": e.timing_jitter_s,
            "ias_noise_rad_per_s": e.ias_noise_rad_per_s,
            "line_pattern_seed": e.line_pattern_seed,
            "line_error_file": e.line_error_file,
        },
        "seed": seed,
        "recording": {
            "file": out.name,
            "format": fmt or out.suffix.lower().lstrip("."),
            "pulses": recording.n_pulses,
            "carrier_revolutions": revolutions,
            "first_pulse_line": 2,
            "ticks": recording.ticks is not None,
        },
        "planetias_version": __version__,
    }


def recorder_pulse_times(scenario, quiet: bool = True) -> np.ndarray:
    """The ideal edge times ``planetias record`` starts from [s]: R * PPR + 1 of them.

    The scenario is simulated (periodic steady state, ``Solution.carrier_pulse_times``) over
    R * PPR + 3 lines at ``_OVERSAMPLE`` samples a line, and every ``_OVERSAMPLE``-th crossing
    kept: the edges are interpolated (Hermite) between samples, and a fault's IAS has content
    up to the encoder's Nyquist order. Both end pulses are dropped (a crossing beyond the
    record's last sample, where the carrier lags under load, is extrapolated), so the first
    edge is line 2 and the R * PPR intervals span R revolutions.

    Raises
    ------
    SimulationError
        The simulation failed (an unstable orbit included).
    """
    from .simulation_report import simulate_scenario

    ppr = scenario.encoder.ppr
    revolutions = scenario.simulation.carrier_revolutions
    # Not through the loader: the schema's and the memory estimate's limits apply to the
    # scenario as given, and the estimate already counts these samples a line
    # (feasibility.RECORD_OVERSAMPLE).
    padded = dataclasses.replace(
        scenario,
        simulation=dataclasses.replace(
            scenario.simulation,
            carrier_revolutions=revolutions + _END_LINES / ppr,
            samples_per_revolution=ppr * _OVERSAMPLE,
        ),
        encoder=dataclasses.replace(scenario.encoder, ppr=ppr * _OVERSAMPLE),
    )
    run = simulate_scenario(padded, quiet=quiet, floquet=False)
    return run.solution.carrier_pulse_times()[_OVERSAMPLE - 1 :: _OVERSAMPLE][1:-1]


def record_command(args) -> int:
    """Simulate, add the encoder artefacts, write the recording and its truth atomically."""
    from planetias.model.simulation import SimulationError

    from .atomic import atomic_write_files
    from .line_error_file import load_line_errors
    from .progress import step
    from .recording_checks import gearset_metadata
    from .recording_io import format_of, recording_bytes, simulated_recording
    from .write_formats import FORMAT_NAMES, sampled_form

    out = check_output_file(args.out, inputs=scenario_inputs(args))
    fmt = FORMAT_NAMES[args.format] if args.format else format_of(out)
    check_output_file(f"{out}.truth.json", inputs=scenario_inputs(args), option="--out")
    rate = args.sample_rate
    if fmt == "wav" and rate is None:
        rate = _WAV_SAMPLE_RATE
    if rate is not None and not (math.isfinite(rate) and rate > 0):
        raise UsageError(f"--sample-rate {rate!r} must be a positive number [Hz]")
    if not (math.isfinite(args.noise) and args.noise >= 0):
        raise UsageError(f"--noise {args.noise!r} must be a number >= 0")
    if not (math.isfinite(args.rise_time) and args.rise_time >= 0):
        raise UsageError(f"--rise-time {args.rise_time!r} must be a number >= 0 [s]")
    if args.seed is not None and args.seed < 0:
        raise UsageError(f"--seed {args.seed} must be a non-negative integer")
    scenario = load_from_args(args)
    seed = scenario.encoder.seed if args.seed is None else args.seed
    ppr = scenario.encoder.ppr
    e = scenario.encoder
    line_offsets = None if e.line_error_file is None else load_line_errors(e.line_error_file, ppr)
    revolutions = scenario.simulation.carrier_revolutions
    truth_name = f"{out.name}.truth.json"
    truth_path = out.with_name(truth_name)
    try:
        edges = recorder_pulse_times(scenario, quiet=args.quiet)
    except SimulationError as error:  # UnstableOrbitError included
        raise CommandFailed(str(error)) from None
    with step("adding the encoder artefacts", quiet=args.quiet):
        try:
            recording = simulated_recording(
                edges,
                ppr,
                counter_clock_Hz=None if rate is not None else e.counter_clock_Hz,
                line_error_rms_rad=e.line_error_rms_rad,
                timing_jitter_s=e.timing_jitter_s,
                ias_noise_rad_per_s=e.ias_noise_rad_per_s,
                seed=seed,
                line_pattern_seed=e.line_pattern_seed,
                line_offsets=line_offsets,
                source=f"planetias record {scenario.name}",
                metadata={
                    "scenario": scenario.name,
                    "seed": seed,
                    "truth": truth_name,
                    "first_pulse_line": 2,  # see recorder_pulse_times
                    "gearset": gearset_metadata(scenario),
                },
            )
            sampled = None
            if rate is not None:
                sampled = sampled_form(
                    recording,
                    rate,
                    kind=args.signal,
                    noise=args.noise,
                    rise_time=args.rise_time,
                    seed=seed,
                )
        except ValueError as error:
            raise ValueError(f"{scenario.source}: encoder: {error}") from None
        truth = truth_document(scenario, seed, recording, out, revolutions, fmt)
        if sampled is not None:
            truth["recording"]["sampled"] = {
                "sample_rate_hz": rate,
                "signal": args.signal,
                "noise_fraction_of_amplitude": args.noise,
                "rise_time_s": args.rise_time,
                "start_time_s": sampled.start_time,
                "samples": int(sampled.channels.shape[1]),
                "channels": ["A", "B", "Z"],
                "index_line": 0,
                "counter": "none: the DAQ's samples replace the counter",
            }
        data = recording_bytes(recording, fmt, sampled)
    truth_text = json.dumps(truth, indent=2, allow_nan=False) + "\n"
    atomic_write_files({out: data, truth_path: truth_text.encode("utf-8")})
    if args.json:
        emit_json({"written": [str(out), str(truth_path)], "truth": truth})
    elif not args.quiet:
        form = "" if sampled is None else f", sampled at {rate:g} Hz ({args.signal})"
        print(
            f"wrote {out} ({recording.n_pulses} pulses{form}, {revolutions:g} carrier "
            f"revolutions, {truth['condition']['label']}, seed {seed}) and {truth_path}"
        )
    return 0


# -- ias ------------------------------------------------------------------------------------------
def _protect_orders(args, ppr: int) -> tuple[list[float], Any]:
    scenario = None
    if args.scenario:
        from .loader import load_scenario

        scenario = load_scenario(args.scenario)
    if args.protect_orders is not None:
        text = args.protect_orders.strip()
        try:
            orders = [float(v) for v in text.split(",") if v.strip()] if text else []
        except ValueError:
            raise ValueError(
                f"--protect-orders {args.protect_orders!r} must be comma-separated numbers"
            ) from None
        bad = [o for o in orders if not (math.isfinite(o) and o > 0)]
        if bad:
            raise ValueError(f"--protect-orders: {bad[0]!r} is not a positive order")
        return orders, scenario
    if scenario is not None:
        return gear_protected_orders(scenario, ppr), scenario
    if args.remove_line_error:
        raise ValueError(
            "--remove-line-error needs the orders to keep: --scenario SCENARIO (its gear "
            "orders) or --protect-orders LIST; without them it would also remove every gear "
            "order that is an integer carrier order"
        )
    return [], None


def periods_length(orders, samples_per_rev: int) -> int | None:
    """Shortest length [samples] holding whole periods of every order (not of a revolution)."""
    from fractions import Fraction

    length = 1
    for order in orders:
        o = Fraction(order).limit_denominator(10**4)
        if abs(float(o) - order) > 1e-12 * max(1.0, order):
            return None
        need = o.denominator * samples_per_rev
        step = need // math.gcd(o.numerator, need)
        length = length * step // math.gcd(length, step)
    return length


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


def noise_report(processed: ProcessedPulses, protect_orders, quiet: bool, full: bool = False):
    """The IAS noise by kind (white, fixed in angle, drift) of a processed recording (its
    edges as ``--encoder`` corrected them, unless the calibration left the gear orders alone),
    said on stderr unless quiet: as a dict (the ``NoiseByKind`` itself with ``full``); None
    for fewer than two revolutions."""
    from planetias.diagnostics import noise_by_kind

    values, clock = processed.recording.counter_values
    train = processed.report.times if processed.report.repaired else values
    if processed.corrected_times is not None and processed.encoder.calibration.separated:
        # a calibration that left the gear orders alone left the pattern whole there: what
        # the uncorrected neighbours of a gear order show is what it holds
        train, clock = processed.corrected_times, None
    if len(train) < 2 * processed.ppr + 1:
        return None
    noise = noise_by_kind(train, processed.ppr, clock_hz=clock, protect_orders=protect_orders)
    if not quiet:
        kept = " (gear orders left out)" if len(protect_orders) else ""
        print(
            f"  noise by kind over {noise.n_revolutions} revolutions: white "
            f"{noise.white_rms:.3g} rad/s rms per interval ({noise.white_rms_averaged:.3g} in "
            f"the average, falls with more revolutions), fixed in angle "
            f"{noise.pattern_rms:.3g} rad/s rms{kept} (does not fall: line-spacing error), "
            f"drift {noise.drift_percent:+.3g} %",
            file=sys.stderr,
        )
    return noise if full else noise.to_dict()


def ias_bytes(processed: ProcessedPulses, fmt: str, report: dict) -> bytes:
    """The ``ias`` output file: NPZ arrays or CSV columns, with the report as JSON."""
    import numpy as np

    ias = processed.ias
    text = json.dumps(report, allow_nan=False)
    if fmt == "npz":
        buffer = io.BytesIO()
        np.savez(
            buffer,
            carrier_angle_rad=ias.angle,
            time_s=ias.time,
            ias_rad_per_s=ias.speed,
            ppr=np.int64(processed.ppr),
            report=np.array(text),
        )
        return buffer.getvalue()
    rows = np.column_stack([ias.angle, ias.time, ias.speed])
    buffer = io.StringIO()
    buffer.write(f"# planetias IAS (elapsed-time method) of {processed.recording.source}\n")
    buffer.write(f"# ppr={processed.ppr}\n# report={text}\n")
    buffer.write("carrier_angle_rad,time_s,ias_rad_per_s\n")
    np.savetxt(buffer, rows, fmt="%.17g", delimiter=",")
    return buffer.getvalue().encode("utf-8")


def ias_command(args) -> int:
    """Recording -> checked pulse train -> IAS file."""
    from .atomic import atomic_write_bytes
    from .progress import step

    out = check_output_file(args.out, inputs=[args.recording, args.scenario])
    fmt = {".npz": "npz", ".csv": "csv"}.get(out.suffix.lower())
    if fmt is None:
        raise ValueError(f"{out}: unknown IAS suffix {out.suffix or '(none)'!r}; use .npz or .csv")
    recording, ppr = read_for_command(args.recording, args.ppr, channel=args.channel)
    protect, scenario = _protect_orders(args, ppr)
    need, why = (3, "") if scenario is None else minimum_pulses(scenario_orders(scenario), ppr)
    with step("checking the pulse train", quiet=args.quiet):
        processed = process_pulses(
            recording,
            ppr,
            repair=args.repair,
            remove_line_error=args.remove_line_error,
            protect_orders=protect,
            min_pulses=need,
            min_pulses_reason=why,
            encoder=args.encoder,
        )
    say_report(processed, args.quiet)
    report = processed.report_dict()
    report["encoder"] = None if processed.encoder is None else processed.encoder.to_dict()
    report["noise_by_kind"] = noise_report(processed, protect, args.quiet)
    atomic_write_bytes(out, ias_bytes(processed, fmt, report))
    if args.json:
        emit_json({"written": str(out), "samples": int(processed.ias.speed.size), **report})
    elif not args.quiet:
        ias = processed.ias
        print(
            format_mapping(
                {
                    "samples": int(ias.speed.size),
                    "revolutions": ias.speed.size / ppr,
                    "mean_ias_rad_per_s": float(ias.speed.mean()),
                    "ias_peak_to_peak_rad_per_s": float(ias.speed.max() - ias.speed.min()),
                }
            )
        )
        print(f"wrote {out}")
    return 0
