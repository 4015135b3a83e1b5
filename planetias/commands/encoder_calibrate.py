"""``planetias encoder-calibrate REC [REC ...] --scenario S --out FILE.json``: the encoder's
line errors from recordings that separate them from the gears.

Each recording is read and checked like ``ias`` does
(:func:`planetias.scenarios.pulses.pulse_pipeline.process_pulses`),
reduced to its mean relative interval by line, and the pattern separated from the gears'
response (:func:`planetias.diagnostics.line_calibration.calibrate_line_errors`): from a
no-load recording alone, from two or more loads (``--load-torque``), or from recordings at one
light load (a rig's drag torque), the scenario's predicted response at that load subtracted
(:func:`planetias.scenarios.pulses.gear_response.predicted_gear_response`) and the error that leaves
stated. A load too high for that (the prediction's error a sizeable part of the gears'
response at the scenario's operating load) is refused with the numbers; ``--leave-gear-orders``
then calibrates away from the gear orders only, leaving them uncorrected (the file says so).
The scenario gives the gear set (its orders), the predicted response and the default load.
The first pulse's line comes from each recording (metadata or index channel); a recording
without one is aligned to the first by its pattern.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from .output_checks import check_output_file, command_inputs
from .pulse_options import add_clock_option
from .support import (
    UsageError,
    add_command,
    add_overrides_option,
    emit_json,
    load_from_args,
    positive_int,
)

__all__ = ["register"]

#: Largest error of the subtracted prediction, as a fraction of the gears' response at the
#: scenario's operating load (rms over the gear orders, as line errors) [-]. Identification
#: reads that response; a calibration leaving a tenth of it in the line errors moves what the
#: fit sees by a tenth, where the fault's and the offset's intervals are a few per cent. The
#: paper's set at 0.5 N m: 0.8 %, so its limit is about 6.6 N m (measured; docs/validation.md).
MAX_BIAS_FRACTION = 0.1

TWO_LOADS = (
    "two loads cannot see the gears' response moving along the lines with the load (the "
    "carrier's wind-up): on the paper's set it left the pattern 124 nrad rms off at the gear "
    "orders, 7 times a no-load calibration's, and identify then gave wrong verdicts; prefer "
    "one recording at no load or a light load (its drag torque as --load-torque), or three "
    "or more loads"
)


def register(subparsers: Any) -> None:
    """Add the ``encoder-calibrate`` command."""
    parser = add_command(
        subparsers,
        "encoder-calibrate",
        run,
        scenario=False,
        help="estimate the encoder's line errors from no-load, light-load or several-load "
        "recordings",
        description="Estimate the angular error of each encoder line [rad] with its standard "
        "deviation from RECORDINGs of one encoder on SCENARIO's gear set: a no-load "
        "recording shows the pattern alone; at one light load (a rig's drag torque) the "
        "scenario's predicted gear response at that load is subtracted and the error that "
        "leaves stated (a load too high for it is refused); recordings at two or more loads "
        "separate the pattern from the gears' response (in proportion to the load). Writes "
        "FILE.json for --encoder of ias, diagnose and identify (and encoder.line_error_file).",
    )
    parser.add_argument("recordings", nargs="+", metavar="RECORDING", help="encoder recordings")
    parser.add_argument(
        "--scenario", required=True, metavar="SCENARIO", help="the gear set (and default load)"
    )
    add_overrides_option(parser)
    parser.add_argument("--out", required=True, metavar="FILE.json", help="calibration to write")
    parser.add_argument(
        "--load-torque",
        metavar="LIST",
        help="comma-separated load of each recording [N m] (0: no load; default: the "
        "scenario's operating load for all)",
    )
    parser.add_argument("--ppr", type=positive_int, metavar="N", help="pulses per revolution")
    parser.add_argument("--channel", metavar="NAME|INDEX", help="the file's encoder channel")
    add_clock_option(parser)
    parser.add_argument("--repair", action="store_true", help="fill missing, drop doubled pulses")
    parser.add_argument(
        "--leave-gear-orders",
        action="store_true",
        help="at one load above zero, do not subtract the predicted gear response: calibrate "
        "away from the gear orders only and leave them uncorrected (the file says so)",
    )


def _loads(args, scenario) -> list[float]:
    n = len(args.recordings)
    if args.load_torque is None:
        return [scenario.parameters.operating.load_torque] * n
    try:
        loads = [float(v) for v in args.load_torque.split(",")]
    except ValueError:
        raise UsageError(f"--load-torque {args.load_torque!r} must be numbers [N m]") from None
    if len(loads) != n or not all(math.isfinite(v) and v >= 0 for v in loads):
        raise UsageError(
            f"--load-torque {args.load_torque!r}: give {n} loads >= 0 [N m], one per recording"
        )
    return loads


def _reduce(args, scenario, loads):
    """Each recording read, checked and reduced to its line pattern, and what it was."""
    from planetias.diagnostics.line_calibration import (
        align_line_errors,
        calibrate_line_errors,
        line_pattern,
    )
    from planetias.scenarios.pulses.pulse_pipeline import (
        gear_protected_orders,
        process_pulses,
        read_with_ppr,
    )

    patterns, described, reference, gear = [], [], None, ()
    for path, load in zip(args.recordings, loads, strict=True):
        recording, ppr = read_with_ppr(
            path, args.ppr, scenario.encoder.ppr, args.channel, args.clock_hz
        )
        gear = gear_protected_orders(scenario, ppr)
        processed = process_pulses(
            recording,
            ppr,
            repair=args.repair,
            min_pulses=3 * ppr + 1,
            min_pulses_reason="three whole revolutions",
        )
        for warning in processed.warnings:
            print(f"planetias: warning: {path}: {warning}", file=sys.stderr)
        values, clock = recording.counter_values
        train = processed.report.times if args.repair else values
        first = recording.metadata.get("first_pulse_line")
        aligned = first is None and reference is not None
        if aligned:
            first, _ = align_line_errors(train, ppr, reference, clock_hz=clock, gear_orders=gear)
        pattern = line_pattern(train, ppr, clock_hz=clock, first_line=int(first or 0))
        if reference is None:
            reference = calibrate_line_errors([pattern], [0.0], ()).line_errors
        if patterns and pattern.ppr != patterns[0].ppr:
            raise ValueError(f"{path}: ppr={pattern.ppr}, {args.recordings[0]}: {patterns[0].ppr}")
        patterns.append(pattern)
        described.append(
            {
                "file": path,
                "load_torque_Nm": load,
                "mean_speed_rad_per_s": pattern.mean_speed,
                "revolutions": pattern.n_revolutions,
                "first_line": int(first or 0),
                "first_line_from": "pattern"
                if aligned
                else ("recording" if first is not None else "none: 0"),
            }
        )
    return patterns, described, gear


def _predicted(args, scenario, patterns, loads, gear) -> tuple[list, list, dict]:
    """The gears' predicted response in each recording at its (one, light) load, its error,
    and what the file says of it; refused when that error is too large a part of the
    response at the scenario's operating load (:data:`MAX_BIAS_FRACTION`)."""
    import numpy as np

    from planetias.diagnostics.line_calibration import line_error_rms
    from planetias.scenarios.pulses.gear_response import UNCERTAINTY, predicted_gear_response

    ppr = patterns[0].ppr
    responses = [
        predicted_gear_response(scenario, load, p.mean_speed, ppr, gear, quiet=args.quiet)
        for p, load in zip(patterns, loads, strict=True)
    ]
    operating = scenario.parameters.operating.load_torque
    at_operating = predicted_gear_response(
        scenario, operating, patterns[0].mean_speed, ppr, gear, uncertain=False, quiet=True
    )
    mask = np.zeros(ppr // 2 + 1, dtype=bool)
    mask[np.rint(gear).astype(int)] = True
    response = line_error_rms(np.where(mask, responses[0].spectrum, 0), ppr)
    bias = line_error_rms(np.where(mask, responses[0].bias, 0), ppr)
    reference = line_error_rms(np.where(mask, at_operating.spectrum, 0), ppr)
    load = loads[0]
    fraction = bias / reference if reference > 0 else 0.0
    limit = load * MAX_BIAS_FRACTION / fraction if fraction > 0 else math.inf
    if fraction > MAX_BIAS_FRACTION:
        raise UsageError(
            f"--load-torque {load:g}: at {load:g} N m the gears' predicted response at the gear "
            f"orders ({response:.3g} rad rms as line errors) is known only to {bias:.3g} rad "
            f"(load +-{UNCERTAINTY['load_torque']:.0%}, mesh stiffness "
            f"+-{UNCERTAINTY['mesh_stiffness_factor']:.0%}, damping "
            f"+-{UNCERTAINTY['mesh_damping_ratio']:.0%}), {fraction:.1%} of their response at "
            f"the scenario's {operating:g} N m (at most {MAX_BIAS_FRACTION:.0%}): too high a "
            f"load for the pattern to be separated there; calibrate below about {limit:.3g} "
            "N m, at no load or at two or more loads (--leave-gear-orders: away from the gear "
            "orders only)"
        )
    context = {
        "predicted_from": f"scenario {scenario.name} ({scenario.condition_label}) at each "
        "recording's load and mean speed, ideal lines, line 0 at the model's zero carrier "
        "angle (as planetias record lays them; a disc indexed elsewhere leaves up to twice "
        "the response subtracted)",
        "condition": f"the prediction is of the scenario's condition "
        f"({scenario.condition_label}): a gearbox recorded in another condition leaves that "
        f"condition's own response at {load:g} N m in the line errors ({load / operating:.2%} "
        "of its signature at the operating load, if in proportion), and identify's estimates "
        "move by about as much; calibrate on the healthy gearbox, or again with the "
        "condition identified (--set condition...)"
        if operating > 0
        else "the prediction is of the scenario's condition",
        "subtracted_rms_rad": response,
        "bias_rms_rad": bias,
        "uncertainty": responses[0].contributions,
        "operating_load_Nm": operating,
        "operating_response_rms_rad": reference,
        "bias_fraction_of_operating_response": fraction,
        "max_bias_fraction": MAX_BIAS_FRACTION,
        "load_limit_Nm": limit,
    }
    return [r.spectrum for r in responses], [r.bias for r in responses], context


def run(args) -> int:
    """Read, reduce, separate, write."""
    import json

    from planetias.diagnostics.line_calibration import calibrate_line_errors
    from planetias.infrastructure.atomic import atomic_write_bytes
    from planetias.scenarios.recordings.encoder_calibration_file import calibration_document

    out = check_output_file(args.out, inputs=command_inputs(args))
    scenario = load_from_args(args)
    loads = _loads(args, scenario)
    patterns, described, gear = _reduce(args, scenario, loads)
    context = {"scenario": scenario.name, "recordings": described}
    predicted = bias = None
    light = len({round(x, 9) for x in loads}) == 1 and loads[0] > 0
    if light and not args.leave_gear_orders:
        predicted, bias, context["gear_response"] = _predicted(
            args, scenario, patterns, loads, gear
        )
    calibration = calibrate_line_errors(
        patterns, loads, gear, predicted=predicted, predicted_bias=bias
    )
    if calibration.method == "loads" and len({round(x, 9) for x in loads}) == 2:
        context["warning"] = TWO_LOADS
        print(f"planetias: warning: {TWO_LOADS}", file=sys.stderr)
    document = calibration_document(calibration, **context)
    text = json.dumps(document, indent=1, allow_nan=False) + "\n"
    atomic_write_bytes(out, text.encode("utf-8"))
    _say(args, out, document, calibration, described)
    return 0


def _say(args, out, document: dict, calibration, described) -> None:
    """The summary on stdout (``--json``: as JSON)."""
    keys = ("method", "separated", "pattern_rms_rad", "noise_rms_rad", "separation_gain")
    summary = {k: document[k] for k in (*keys, "residual_ratio", "bias_rms_rad")}
    if args.json:
        emit_json({"written": str(out), **summary, "recordings": described})
        return
    if args.quiet:
        return
    gain, ratio = summary["separation_gain"], summary["residual_ratio"]
    if calibration.method == "light load":
        gears = (
            f"the predicted gear response ({calibration.subtracted_rms * 1e9:.3g} nrad rms) "
            f"subtracted, leaving {calibration.bias_rms * 1e9:.3g} nrad (in the +-)"
        )
    elif calibration.separated:
        gears = f"separated at {gain:.3g} times the noise of a plain average"
    else:
        gears = "NOT separated (equal loads: left uncorrected)"
    print(
        f"{calibration.method}: line errors {calibration.pattern_rms * 1e6:.3g} urad rms, "
        f"each +- {calibration.noise_rms * 1e6:.3g} urad; gear orders {gears}"
        + ("" if ratio is None else f"; recordings about the fit at {ratio:.3g} times their noise")
    )
    print(f"wrote {out}")
