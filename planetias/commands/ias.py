"""``planetias ias RECORDING --out FILE``: an encoder recording back to IAS, with its report.

The recording is read, its pulse train checked (and repaired, corrected for the line-spacing
error or a calibration on request: :func:`planetias.scenarios.pulses.pulse_pipeline.process_pulses`)
and the carrier IAS on the encoder's equal-angle grid (elapsed-time method) written with the
quality report and the noise by kind (:func:`planetias.scenarios.recordings.ias_file.ias_bytes`).
"""

from __future__ import annotations

import math
import sys
from typing import Any

from planetias.scenarios.pulses.pulse_pipeline import (
    ProcessedPulses,
    gear_protected_orders,
    minimum_pulses,
    noise_of,
    process_pulses,
    read_with_ppr,
    scenario_orders,
)

from .output_checks import check_output_file, command_inputs
from .pulse_options import add_pulse_options, check_pulse_inputs, say_report
from .support import add_command, emit_json, format_mapping

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``ias`` command."""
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
    """The IAS noise by kind of a processed recording
    (:func:`~planetias.scenarios.pulses.pulse_pipeline.noise_of`),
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


def ias_command(args) -> int:
    """Recording -> checked pulse train -> IAS file."""
    from planetias.infrastructure.atomic import atomic_write_bytes
    from planetias.infrastructure.progress import step
    from planetias.scenarios.recordings.ias_file import ias_bytes

    out = check_output_file(args.out, inputs=command_inputs(args))
    check_pulse_inputs(args)
    fmt = {".npz": "npz", ".csv": "csv"}.get(out.suffix.lower())
    if fmt is None:
        raise ValueError(f"{out}: unknown IAS suffix {out.suffix or '(none)'!r}; use .npz or .csv")
    recording, ppr = read_with_ppr(
        args.recording, args.ppr, channel=args.channel, clock_hz=args.clock_hz
    )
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
