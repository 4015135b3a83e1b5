"""``planetias record`` and ``planetias ias``: encoder recordings from a scenario, and back to IAS.

``record SCENARIO --out FILE`` simulates the scenario and writes what the carrier encoder would
have recorded (the rising-edge time of every line crossing, with the scenario's encoder
artefacts, seeded) as CSV, NPZ or HDF5 by the suffix of FILE, and ``FILE.truth.json`` beside it
with what was simulated. ``ias RECORDING --out FILE`` turns a recording into the IAS on the
encoder's equal-angle grid (elapsed-time method) after a quality check of the pulse train.

The simulation and its artefacts are :func:`~.recorder.record_scenario`'s; the pulse check and
the IAS are :func:`~.pulse_pipeline.process_pulses`'s, which ``diagnose`` and ``identify`` run
too.
"""

from __future__ import annotations

import io
import json
import math
import sys
from typing import Any

from planetias.scenarios.pulse_pipeline import (
    ProcessedPulses,
    gear_protected_orders,
    minimum_pulses,
    noise_of,
    process_pulses,
    read_with_ppr,
    report_summary,
    scenario_orders,
)

from .output_checks import check_output_file, scenario_inputs
from .support import (
    CommandFailed,
    UsageError,
    add_command,
    emit_json,
    format_mapping,
    load_from_args,
    positive_int,
)

__all__ = ["add_pulse_options", "register", "say_report"]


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


def record_command(args) -> int:
    """Simulate, add the encoder artefacts, write the recording and its truth atomically."""
    from planetias.model.simulation import SimulationError
    from planetias.scenarios.atomic import atomic_write_files
    from planetias.scenarios.recorder import record_scenario
    from planetias.scenarios.recording_io import format_of, recording_bytes
    from planetias.scenarios.write_formats import FORMAT_NAMES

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
    truth_path = out.with_name(f"{out.name}.truth.json")
    try:
        recorded = record_scenario(
            scenario,
            args.seed,
            sample_rate=rate,
            signal=args.signal,
            noise=args.noise,
            rise_time=args.rise_time,
            truth_name=truth_path.name,
            quiet=args.quiet,
        )
    except SimulationError as error:  # UnstableOrbitError included
        raise CommandFailed(str(error)) from None
    truth = recorded.truth(out, fmt)
    data = recording_bytes(recorded.recording, fmt, recorded.sampled)
    truth_text = json.dumps(truth, indent=2, allow_nan=False) + "\n"
    atomic_write_files({out: data, truth_path: truth_text.encode("utf-8")})
    if args.json:
        emit_json({"written": [str(out), str(truth_path)], "truth": truth})
    elif not args.quiet:
        form = "" if recorded.sampled is None else f", sampled at {rate:g} Hz ({args.signal})"
        revolutions = scenario.simulation.carrier_revolutions
        print(
            f"wrote {out} ({recorded.recording.n_pulses} pulses{form}, {revolutions:g} carrier "
            f"revolutions, {truth['condition']['label']}, seed {recorded.seed}) and {truth_path}"
        )
    return 0


# -- ias ------------------------------------------------------------------------------------------
def _protect_orders(args, ppr: int) -> tuple[list[float], Any]:
    scenario = None
    if args.scenario:
        from planetias.scenarios.loader import load_scenario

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


def noise_report(processed: ProcessedPulses, protect_orders, quiet: bool, full: bool = False):
    """The IAS noise by kind of a processed recording (:func:`~.pulse_pipeline.noise_of`),
    said on stderr unless quiet: as a dict (the ``NoiseByKind`` itself with ``full``); None
    for fewer than two revolutions."""
    noise = noise_of(processed, protect_orders)
    if noise is None:
        return None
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
    from planetias.scenarios.atomic import atomic_write_bytes
    from planetias.scenarios.progress import step

    out = check_output_file(args.out, inputs=[args.recording, args.scenario])
    fmt = {".npz": "npz", ".csv": "csv"}.get(out.suffix.lower())
    if fmt is None:
        raise ValueError(f"{out}: unknown IAS suffix {out.suffix or '(none)'!r}; use .npz or .csv")
    recording, ppr = read_with_ppr(args.recording, args.ppr, channel=args.channel)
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
