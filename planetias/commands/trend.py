"""``planetias trend DIR``: each gearbox's estimates over time, and the changes that count.

Reads ``DIR/results.csv`` of ``planetias batch`` (:mod:`planetias.scenarios.batch.trend`), writes
``DIR/trend.csv`` (one row per recording: its estimates, their intervals and any change
flagged against the gearbox's first recording) and ``DIR/trend.png``, and prints one line per
flagged change. Needs nothing beyond the core install.

Exit codes: 0 (changes or not); 2 a folder without a batch table, or a table that is not one
(a cell that is not of its column's type, not UTF-8, too long). ``trend.csv`` and
``trend.png`` are written as a set; a ``results.parquet`` that cannot be read or disagrees
with ``results.csv`` is said in a warning (the trend is of the CSV).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from .support import UsageError, add_command, emit_json

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``trend`` command."""
    parser = add_command(
        subparsers,
        "trend",
        trend_command,
        scenario=False,
        help="each gearbox's estimates over time from a batch folder, changes flagged",
        description="Read DIR/results.csv of planetias batch, order each gearbox's recordings "
        "by their manifest time, and flag a tooth stiffness loss or eccentricity depth whose "
        "95 % interval no longer overlaps the gearbox's first one (a rising loss, an "
        "eccentricity that appears) and a verdict that changes. Writes DIR/trend.csv and "
        "DIR/trend.png.",
    )
    parser.add_argument("folder", metavar="DIR", help="the --out folder of planetias batch")


def trend_command(args) -> int:
    """Read the table, flag the changes, write the trend table and figure as a set."""
    from planetias.infrastructure.atomic import atomic_write_files
    from planetias.scenarios.batch.table import check_parquet, read_table
    from planetias.scenarios.batch.trend import gearbox_trends, trend_changes, trend_csv
    from planetias.scenarios.recordings.input_files import shown_path
    from planetias.scenarios.reports.batch_figures import trend_figure
    from planetias.scenarios.reports.figure_io import figure_bytes

    from .output_checks import check_output_file

    folder = Path(args.folder)
    table = folder / "results.csv"
    if not table.exists():
        raise UsageError(
            f"{shown_path(args.folder)}: no results.csv (the --out folder of planetias batch?)"
        )
    for name in ("trend.csv", "trend.png"):  # the table is an input they never replace
        check_output_file(str(folder / name), inputs=[str(table)], option="DIR")
    rows = read_table(table)
    for problem in check_parquet(folder / "results.parquet", rows):
        print(f"planetias: warning: {problem}", file=sys.stderr)
    trends = gearbox_trends(rows)
    changes = trend_changes(trends)
    text = trend_csv(trends).encode("utf-8")
    picture = figure_bytes(trend_figure(trends))
    # one set: a failure or Ctrl-C leaves both old files or both new ones
    atomic_write_files({folder / "trend.csv": text, folder / "trend.png": picture})
    if args.json:
        emit_json({"changes": changes, "trend_csv": str(folder / "trend.csv")})
        return 0
    recordings = sum(len(v) for v in trends.values())
    print(f"{len(trends)} gearbox(es), {recordings} recordings; {len(changes)} change(s)")
    for line in changes:
        print(f"  {line}")
    if not args.quiet:
        print(f"wrote {folder / 'trend.csv'}, {folder / 'trend.png'}")
    return 0
