"""``planetias map SCENARIO --out DIR``: where the paper's discriminant holds.

The computation is :func:`planetias.scenarios.reports.discriminant_map.discriminant_map`, the
figures
:mod:`planetias.scenarios.reports.map_figures`; this module parses, calls, prints and writes
``map.json``, ``map.md`` and the heat maps into ``--out`` (atomically).
"""

from __future__ import annotations

import argparse
from typing import Any

from .output_checks import check_output_dir, scenario_inputs
from .support import add_command, emit_json, jsonable, load_from_args

__all__ = ["register", "run"]


def _numbers(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list") from None


def _names(text: str) -> list[str]:
    return [v.strip() for v in text.split(",") if v.strip()]


def register(subparsers: Any) -> None:
    """Add the ``map`` command."""
    parser = add_command(
        subparsers,
        "map",
        run,
        help="the paper's kurtosis rule over sun offset x fault size, per torque balance",
        description="Simulate the scenario over a grid of sun offsets [um] and fault sizes "
        "(stiffness loss of tooth 0 of the sun, or with --fault of planet 0 or the ring) for "
        "each torque balance and eccentricity model; "
        "report the raw and reconstructed kurtosis, the SER at 1x-3x mesh, and whether the "
        "paper's rule (reconstructed kurtosis above 4.5: fault) is right. Diagnose-only.",
    )
    parser.add_argument("--out", metavar="DIR", required=True, help="write map.json, map.md, PNGs")
    parser.add_argument(
        "--offsets", type=_numbers, default=[0, 5, 10, 20, 35, 50], help="offsets [um], a,b,c"
    )
    parser.add_argument(
        "--faults", type=_numbers, default=[0, 0.05, 0.1, 0.2, 0.3, 0.5], help="losses, a,b,c"
    )
    parser.add_argument(
        "--balances",
        type=_names,
        default=["paper", "classical", "pin_compliant"],
        help="torque balances, and translational_torsional (Lin-Parker, sun on its bearing)",
    )
    parser.add_argument(
        "--models",
        type=_names,
        default=["transmission_error"],
        help="eccentricity models: transmission_error, modulation, both",
    )
    parser.add_argument("--phase-deg", type=float, default=0.0, help="offset phase [deg]")
    parser.add_argument(
        "--fault",
        choices=("sun", "planet", "ring"),
        default="sun",
        help="where the fault is: tooth 0 of the sun, of planet 0 or of the ring (the rule "
        "read at that gear's abnormal order)",
    )


def run(args: argparse.Namespace) -> int:
    """Compute the map, print its table, write the files."""
    from planetias.infrastructure.atomic import atomic_output_dir
    from planetias.infrastructure.progress import Progress
    from planetias.scenarios.reports.discriminant_map import (
        check_map_axes,
        discriminant_map,
        map_table,
    )
    from planetias.scenarios.reports.map_figures import write_map_figures

    check_output_dir(args.out, scenario_inputs(args))
    check_map_axes(args.offsets, args.faults, args.balances, args.models, args.phase_deg)
    scenario = load_from_args(args)
    with Progress(None, "mapping", quiet=args.quiet) as bar:
        result = discriminant_map(
            scenario,
            args.offsets,
            args.faults,
            args.balances,
            args.models,
            args.phase_deg,
            progress=lambda done, total: bar.update(),
            fault=args.fault,
        )
    table = map_table(result)
    with atomic_output_dir(args.out) as out:
        out.write_json("map.json", jsonable(result))
        out.write_text("map.md", table)
        write_map_figures(result, out.staging)
    if args.json:
        emit_json(jsonable(result))
    else:
        print(table, end="")
        print(f"{result['seconds']:.0f} s; wrote map.json, map.md and figures into {args.out}")
    return 0
