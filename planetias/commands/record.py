"""``planetias record SCENARIO --out FILE``: a simulated encoder recording and its truth.

The scenario is simulated and its encoder's artefacts added (:func:`planetias.record`, that is
:func:`planetias.scenarios.recordings.recorder.record_scenario`); the rising-edge time of every line
crossing is written as CSV, NPZ, HDF5, MATLAB, TDMS or WAV by ``--format`` or the suffix of
FILE, with ``FILE.truth.json`` beside it saying what was simulated, atomically together.
"""

from __future__ import annotations

import json
import math
from typing import Any

from .output_checks import check_output_file, scenario_inputs
from .support import CommandFailed, UsageError, add_command, emit_json, load_from_args

__all__ = ["FORMAT_CHOICES", "register"]


def register(subparsers: Any) -> None:
    """Add the ``record`` command."""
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


#: ``record --format`` names.
FORMAT_CHOICES = ("csv", "npz", "h5", "hdf5", "mat", "mat73", "tdms", "wav")

#: ``record``'s sample rate for a WAV file when ``--sample-rate`` is not given [Hz].
_WAV_SAMPLE_RATE = 2e6


def record_command(args) -> int:
    """Simulate, add the encoder artefacts, write the recording and its truth atomically."""
    from planetias.infrastructure.atomic import atomic_write_files
    from planetias.model.simulation import SimulationError
    from planetias.scenarios.recordings.recorder import record_scenario
    from planetias.scenarios.recordings.recording_io import format_of, recording_bytes
    from planetias.scenarios.recordings.write_formats import FORMAT_NAMES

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
