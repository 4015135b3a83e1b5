"""``planetias batch REC... | --manifest FILE.csv --scenario S --out DIR``: many recordings.

Each recording is diagnosed and identified as one task on Dask (:mod:`planetias.batch_task`,
:mod:`planetias.scenarios.batch.engine`): a local cluster of ``--workers`` processes, or the
workers of the
scheduler at ``--scheduler ADDRESS`` (they must see the recordings at the same paths).
``DIR`` receives ``results/<name>.json`` per recording, ``results.csv`` and
``results.parquet`` (:mod:`planetias.scenarios.batch.table`), each written as its task ends, and
``summary.png`` at the end. A rerun skips the recordings whose result matches their
content, scenario and options. Progress on stderr.

Needs the ``fleet`` extra (``pip install 'planetias[fleet]'``: dask[distributed], pyarrow);
without it the command says so and exits with 2 before any work.

Exit codes: 0 every recording done; 1 some recordings failed (their rows say why); 2 bad
input (a manifest, scenario or option; the fleet extra missing).
"""

from __future__ import annotations

import sys
from typing import Any

from .pulse_options import add_clock_option
from .support import (
    CommandFailed,
    UsageError,
    add_command,
    add_overrides_option,
    emit_json,
    non_negative_int,
    positive_int,
)

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``batch`` command."""
    parser = add_command(
        subparsers,
        "batch",
        batch_command,
        scenario=False,
        help="diagnose and identify many recordings on Dask workers (results table, resumable)",
        description="Diagnose and identify every RECORDING (or every row of --manifest) as one "
        "task on Dask, writing DIR/results/<name>.json, DIR/results.csv and "
        "DIR/results.parquet as each ends, and DIR/summary.png. A rerun skips what is done. "
        "A manifest is a CSV with the columns recording (required), scenario, set "
        "(KEY=VALUE;...), gearbox, time. Needs pip install 'planetias[fleet]'.",
    )
    parser.add_argument("recordings", nargs="*", metavar="REC", help="recordings to process")
    parser.add_argument("--manifest", metavar="FILE.csv", help="CSV of recordings (see above)")
    parser.add_argument(
        "--scenario",
        metavar="SCENARIO",
        help="scenario of the recordings (of the manifest rows that name none)",
    )
    add_overrides_option(parser)
    parser.add_argument("--out", metavar="DIR", required=True, help="folder of the results")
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
    parser.add_argument(
        "--diagnose-only", action="store_true", help="the diagnosis only, no model fit"
    )
    parser.add_argument(
        "--ppr",
        type=positive_int,
        metavar="N",
        help="pulses per revolution of recordings that do not say (must agree where they do)",
    )
    add_clock_option(parser)
    parser.add_argument(
        "--channel", metavar="NAME|INDEX", help="the recordings' encoder channel (or A,B[,Z])"
    )


def batch_command(args) -> int:
    """Check the inputs, run the tasks, write the table and the figure."""
    import dataclasses

    from planetias.scenarios.batch.cluster_options import check_scheduler, check_workers
    from planetias.scenarios.batch.engine import FLEET_HINT, missing_fleet, run_tasks
    from planetias.scenarios.batch.manifest import (
        ManifestError,
        check_items,
        items_from_recordings,
        read_manifest,
    )

    from .output_checks import check_output_dir, command_inputs

    if bool(args.recordings) == bool(args.manifest):
        raise UsageError("give recordings or --manifest FILE.csv (one of the two)")
    if args.scheduler is None:
        check_workers(args.workers)
    else:
        check_scheduler(args.scheduler)  # before the cluster is touched
    missing = missing_fleet(need_dask=bool(args.workers or args.scheduler is not None))
    if missing:
        raise UsageError(f"batch needs {', '.join(missing)}: {FLEET_HINT}")
    try:
        if args.manifest:
            items = read_manifest(args.manifest, args.scenario, args.overrides)
        else:
            items = items_from_recordings(args.recordings, args.scenario, args.overrides)
        given = {"ppr": args.ppr, "clock_hz": args.clock_hz, "channel": args.channel}
        items = [dataclasses.replace(item, **given) for item in items]
        inputs = command_inputs(args, scenarios=[(i.scenario, i.overrides) for i in items])
        out = check_output_dir(args.out, [*inputs, *(i.recording for i in items)])
        check_items(items, args.manifest)  # every row's scenario, before any work
    except ManifestError as error:
        raise UsageError(str(error)) from None
    from planetias.batch_task import recording_tasks

    tasks = recording_tasks(items, args.diagnose_only)
    docs = run_tasks(tasks, out, workers=args.workers, scheduler=args.scheduler, quiet=args.quiet)
    from planetias.scenarios.batch.table import row_from_document
    from planetias.scenarios.reports.batch_figures import batch_figure
    from planetias.scenarios.reports.figure_io import save_figure

    rows = [row_from_document(d) for d in docs]
    save_figure(batch_figure(rows), out / "summary.png")
    failed = [r for r in rows if r["status"] != "ok"]
    if args.json:
        emit_json({"results": rows, "failed": len(failed), "out": str(out)})
    elif not args.quiet:
        print(f"{len(rows) - len(failed)}/{len(rows)} recordings done; table {out}/results.csv")
        for row in failed:
            print(f"  failed {row['file']}: {row['error']}", file=sys.stderr)
    if failed:
        raise CommandFailed(f"{len(failed)} of {len(rows)} recordings failed (see results.csv)")
    return 0
