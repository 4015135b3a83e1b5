"""``planetias baseline REC [REC ...] --scenario S --out TUNED.yaml``: a gearbox's own model
from its healthy recordings.

Each recording is read and checked as ``identify`` reads it; the scenario's structural values
the recordings can tell are fitted jointly over all of them (one operating point each: its
load as given by ``--load-torque``, its speed and encoder alignment fitted)
(:func:`planetias.baseline`). Writes ``TUNED.yaml`` (the scenario with the tuned values,
each commented with its estimate, its standard deviation and the recordings), ``TUNED.json``
(the whole report) and ``TUNED.png`` (the figure), as one set.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from .output_checks import check_output_file, command_inputs
from .pulse_options import add_clock_option
from .support import UsageError, add_command, add_overrides_option, emit_json, load_from_args

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``baseline`` command."""
    parser = add_command(
        subparsers,
        "baseline",
        run,
        scenario=False,
        help="tune a scenario to a gearbox's healthy recordings (its own model)",
        description="Fit the structural values of SCENARIO's gearbox (damping ratios, pin, "
        "shaft and bearing stiffnesses, inertias, the mesh stiffness factor) that healthy "
        "RECORDINGs can tell, jointly over all of them, each recording one operating point "
        "(--load-torque; speed measured). What they cannot tell stays at the scenario's "
        "value and the report says why. Writes TUNED.yaml, TUNED.json and TUNED.png; "
        "identify against TUNED.yaml judges later recordings against this gearbox.",
    )
    parser.add_argument("recordings", nargs="+", metavar="RECORDING", help="healthy recordings")
    parser.add_argument("--scenario", required=True, metavar="SCENARIO", help="the gear set")
    add_overrides_option(parser)
    parser.add_argument("--out", required=True, metavar="TUNED.yaml", help="scenario to write")
    parser.add_argument(
        "--load-torque",
        metavar="LIST",
        help="comma-separated load of each recording [N m] (default: the scenario's for all)",
    )
    parser.add_argument("--ppr", type=int, metavar="N", help="pulses per revolution")
    parser.add_argument("--channel", metavar="NAME|INDEX", help="the files' encoder channel")
    add_clock_option(parser)
    parser.add_argument("--repair", action="store_true", help="fill missing, drop doubled pulses")
    parser.add_argument(
        "--encoder", metavar="FILE.json", help="an encoder-calibrate file, applied first"
    )
    parser.add_argument(
        "--max-iterations", type=int, metavar="N", help="residual evaluations of the fit"
    )
    parser.add_argument(
        "--positions",
        action="store_true",
        help="fit the planets' position errors too (where the scenario's are not known)",
    )


def _loads(args, scenario) -> list[float]:
    n = len(args.recordings)
    if args.load_torque is None:
        return [scenario.parameters.operating.load_torque] * n
    try:
        loads = [float(v) for v in args.load_torque.split(",")]
    except ValueError:
        raise UsageError(f"--load-torque {args.load_torque!r} must be numbers [N m]") from None
    if len(loads) != n or not all(math.isfinite(v) and v > 0 for v in loads):
        raise UsageError(
            f"--load-torque {args.load_torque!r}: give {n} loads > 0 [N m], one per recording"
        )
    return loads


def run(args) -> int:
    """Read, fit, write."""
    from pathlib import Path

    out = Path(args.out)
    if out.suffix not in (".yaml", ".yml"):
        raise UsageError(f"--out {args.out!r} must end in .yaml or .yml (a scenario)")
    inputs = command_inputs(args)
    for path in (out, out.with_suffix(".json"), out.with_suffix(".png")):
        check_output_file(str(path), inputs=inputs)
    if args.max_iterations is not None and args.max_iterations < 1:
        raise UsageError(f"--max-iterations {args.max_iterations} must be >= 1")
    scenario = load_from_args(args)
    loads = _loads(args, scenario)
    import planetias
    from planetias.infrastructure.atomic import atomic_write_files
    from planetias.infrastructure.progress import Progress
    from planetias.scenarios.reports.figure_io import figure_bytes

    settings = {}
    if args.max_iterations is not None:
        settings["max_iterations"] = args.max_iterations
    if args.positions:
        settings["positions"] = True
    with Progress(None, "tuning", quiet=args.quiet) as bar:

        def progress(stage, iteration, cost):
            bar.label = f"tuning ({stage}, iteration {iteration}, chi-square {2 * cost:.4g})"
            bar.update(1)

        result = planetias.baseline(
            args.recordings,
            scenario,
            loads,
            ppr=args.ppr,
            channel=args.channel,
            clock_hz=args.clock_hz,
            repair=args.repair,
            encoder=args.encoder,
            progress=progress,
            **settings,
        )
    import json

    report = out.with_suffix(".json")
    files = {
        out: result.scenario_text(report.name).encode("utf-8"),
        report: (json.dumps(result.to_dict(), indent=1, allow_nan=False) + "\n").encode(),
        out.with_suffix(".png"): figure_bytes(result.plot()),
    }
    atomic_write_files(files)
    if args.json:
        emit_json(result.to_dict())
    elif not args.quiet:
        _say(result, files)
    return 0


def _say(result, files) -> None:
    r = result.result
    for v in r.tuned:
        how = "" if v.kind == "tuned" else "  (in combination)"
        if v.additive:  # a planet's position error: shown in degrees
            print(
                f"{v.name:28s} {math.degrees(v.estimate):11.4g} {'deg':8s} +- "
                f"{math.degrees(v.relative_std):.2g} deg  "
                f"(scenario {math.degrees(v.scenario):.4g}){how}"
            )
            continue
        print(
            f"{v.name:28s} {v.estimate:11.4g} {v.unit:8s} +- {100 * v.relative_std:5.2g} %  "
            f"(scenario {v.scenario:.4g}){how}"
        )
    held = [u for u in r.untold if u.relative_std != math.inf]
    if held:
        print("kept at the scenario's value: " + ", ".join(u.name for u in held))
    for record in r.records:
        print(
            f"{record.source}: {record.load_torque:g} N m, residual "
            f"{record.residual_over_noise:.3g} times its noise"
        )
    if not r.converged:
        print(f"planetias: warning: the fit did not converge ({r.message})", file=sys.stderr)
    print(f"wrote {', '.join(str(p) for p in files)}")
