"""``planetias sweep SCENARIO --grid KEY=V1,V2,... [--grid ...] --out DIR``: a grid of runs.

Every point of the grids
(:mod:`planetias.scenarios.batch.sweep_grid`) is simulated like ``planetias record`` and
diagnosed like ``planetias diagnose``
(:mod:`planetias.sweep_task`), one Dask task each, on the batch
engine (:mod:`planetias.scenarios.batch.engine`): ``DIR/results/<point>.json``, ``DIR/results.csv``
and
``DIR/results.parquet`` as each point ends, ``DIR/sweep.png`` at the end (one or two keys);
a rerun skips the points done. Needs the ``fleet`` extra (``--workers 0`` needs pyarrow
only).

Exit codes: 0 every point done; 1 some points failed (their rows say why); 2 bad input.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from .support import (
    CommandFailed,
    UsageError,
    add_command,
    emit_json,
    load_from_args,
    non_negative_int,
)

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``sweep`` command."""
    parser = add_command(
        subparsers,
        "sweep",
        sweep_command,
        help="simulate and diagnose a scenario over a grid of values, on Dask workers",
        description="Simulate SCENARIO at every point of the grids (the Cartesian product of "
        "each --grid KEY=V1,V2,...) as planetias record does and diagnose it as planetias "
        "diagnose does, one task per point; write DIR/results.csv, DIR/results.parquet, "
        "DIR/results/<point>.json as each ends, and DIR/sweep.png. A rerun skips the points "
        "done. Needs pip install 'planetias[fleet]'.",
    )
    parser.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="KEY=V1,V2,...",
        help="a scenario key and its values (repeatable: the grids multiply)",
    )
    parser.add_argument("--out", metavar="DIR", required=True, help="folder of the results")
    parser.add_argument("--seed", type=non_negative_int, metavar="N", help="encoder noise seed")
    parser.add_argument(
        "--workers",
        type=non_negative_int,
        default=2,
        metavar="N",
        help="local worker processes (default 2; 0: one after another in this process)",
    )
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://host:8786"
    )


def sweep_command(args) -> int:
    """Check the grid, run the points, write the table and the figure."""
    from planetias.scenarios.batch.cluster_options import check_scheduler, check_workers
    from planetias.scenarios.batch.engine import FLEET_HINT, missing_fleet, run_tasks
    from planetias.scenarios.batch.sweep_grid import (
        GridError,
        check_grid_values,
        grid_points,
        parse_grid,
    )

    from .output_checks import check_output_dir, scenario_inputs

    if args.scheduler is None:
        check_workers(args.workers)
    else:
        check_scheduler(args.scheduler)  # before the cluster is touched
    missing = missing_fleet(need_dask=bool(args.workers or args.scheduler is not None))
    if missing:
        raise UsageError(f"sweep needs {', '.join(missing)}: {FLEET_HINT}")
    out = check_output_dir(args.out, scenario_inputs(args))
    try:
        grids = [parse_grid(g) for g in args.grid]
        points = grid_points(grids)
    except GridError as error:
        raise UsageError(str(error)) from None
    load_from_args(args)  # the scenario and --set checked before any work
    spec = str(Path(args.scenario).resolve()) if Path(args.scenario).is_file() else args.scenario
    try:
        check_grid_values(spec, args.overrides, grids, points)  # every value, before any work
    except GridError as error:
        raise UsageError(str(error)) from None
    from planetias.sweep_task import sweep_row, sweep_tasks

    tasks, columns = sweep_tasks(spec, tuple(args.overrides), points, args.seed)
    docs = run_tasks(
        tasks,
        out,
        workers=args.workers,
        scheduler=args.scheduler,
        quiet=args.quiet,
        label="sweep",
        table=(sweep_row, columns),
    )
    from planetias.scenarios.reports.sweep_figures import sweep_figure

    rows = [sweep_row(d) for d in docs]
    figure = sweep_figure(rows, [k for k, _ in grids], out / "sweep.png")
    failed = [r for r in rows if r["status"] != "ok"]
    if args.json:
        emit_json({"results": rows, "failed": len(failed), "out": str(out)})
    elif not args.quiet:
        keys = [k for k, _ in grids]
        for row in rows:
            point = ", ".join(f"{k}={row[k]}" for k in keys)
            what = row["verdict"] if row["status"] == "ok" else f"error: {row['error']}"
            print(f"{point}: {what}")
        print(f"table {out}/results.csv" + (f", figure {figure}" if figure else ""))
    for row in failed:
        print(f"planetias: failed {row['name']}: {row['error']}", file=sys.stderr)
    if failed:
        raise CommandFailed(f"{len(failed)} of {len(rows)} points failed (see results.csv)")
    return 0
