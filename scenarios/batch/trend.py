"""Each gearbox's history in a batch table: its estimates over time, and the changes that count.

The rows of a ``results.csv`` (:mod:`.table`) are grouped by gearbox and ordered by
their time (:func:`~.manifest.time_value`; rows without a time keep the table's order
after those with one). For the tooth stiffness loss and the eccentricity depth, every
recording is compared with the gearbox's first recording that has that estimate, its
*baseline*: a change is flagged when the two 95 % intervals do not overlap, i.e. when the
intervals cannot explain it (for two independent estimates with similar deviations,
disjoint 95 % intervals mean a difference of more than 2.8 standard deviations of the
difference, p < 0.006). A loss that rises is ``rises``; a depth whose baseline interval
starts at zero (no eccentricity selected, the interval's upper end the bound from the larger
model) and whose later interval lies above it ``appears``; a fall ``falls``. A verdict
that differs from the gearbox's previous one is flagged too (the only change a
``--diagnose-only`` table can show).
"""

from __future__ import annotations

import csv
import io

from .manifest import time_value

__all__ = ["TREND_QUANTITIES", "gearbox_trends", "trend_changes", "trend_csv"]

#: The estimates followed over time.
TREND_QUANTITIES = ("tooth_stiffness_loss", "eccentricity_depth", "eccentricity_offset_um")


def _interval(row: dict, name: str):
    value = row.get(name)
    if value is None:
        return None
    lo, hi = row.get(f"{name}_lo"), row.get(f"{name}_hi")
    return (value if lo is None else lo, value if hi is None else hi)


def _change(baseline: dict, row: dict, name: str) -> str:
    first, now = _interval(baseline, name), _interval(row, name)
    if first is None or now is None or row is baseline:
        return ""
    if now[0] > first[1]:
        return "appears" if baseline[name] == 0.0 else "rises"
    if now[1] < first[0]:
        return "falls"
    return ""


def gearbox_trends(rows: list[dict]) -> dict[str, list[dict]]:
    """The rows done (``status == 'ok'``), by gearbox, in time order, each with ``_t`` (its
    time as a number, or its place in the table), ``_flags`` (the quantities changed) and
    ``NAME_change`` for each of :data:`TREND_QUANTITIES` and ``verdict``."""
    groups: dict[str, list[dict]] = {}
    for index, row in enumerate(rows):
        if row.get("status") != "ok":
            continue
        moment = row.get("time")
        key = (0, time_value(moment)) if moment else (1, float(index))
        groups.setdefault(row.get("gearbox") or "", []).append({**row, "_key": key})
    trends = {}
    for gearbox, members in groups.items():
        members.sort(key=lambda r: r["_key"])
        baselines = {}
        previous = None
        for place, row in enumerate(members):
            row["_t"] = row["_key"][1] if row["_key"][0] == 0 else float(place)
            row["_flags"] = set()
            for name in TREND_QUANTITIES:
                if name not in baselines and _interval(row, name) is not None:
                    baselines[name] = row
                change = _change(baselines[name], row, name) if name in baselines else ""
                row[f"{name}_change"] = change
                if change:
                    row["_flags"].add(name)
            changed = previous is not None and row.get("verdict") != previous.get("verdict")
            row["verdict_change"] = (
                f"{previous.get('verdict')} -> {row.get('verdict')}" if changed else ""
            )
            if changed:
                row["_flags"].add("verdict")
            previous = row
        trends[gearbox] = members
    return trends


def trend_changes(trends: dict[str, list[dict]]) -> list[str]:
    """One sentence per flagged change, gearbox by gearbox."""
    lines = []
    for gearbox, members in sorted(trends.items()):
        first = {n: next((r for r in members if _interval(r, n)), None) for n in TREND_QUANTITIES}
        for row in members:
            when = row.get("time") or row.get("name")
            for name in TREND_QUANTITIES:
                change = row[f"{name}_change"]
                if change:
                    base = first[name]
                    lo, hi = _interval(row, name)
                    b_lo, b_hi = _interval(base, name)
                    lines.append(
                        f"{gearbox}: {name.replace('_', ' ')} {change} at {when}: "
                        f"{row[name]:.4g} [{lo:.4g}, {hi:.4g}] against {base[name]:.4g} "
                        f"[{b_lo:.4g}, {b_hi:.4g}] at {base.get('time') or base['name']}"
                    )
            if row["verdict_change"]:
                lines.append(f"{gearbox}: verdict {row['verdict_change']} at {when}")
    return lines


def trend_csv(trends: dict[str, list[dict]]) -> str:
    """``trend.csv``: gearbox, time, name, verdict and its change, each followed estimate with
    its interval and change."""
    columns = ["gearbox", "time", "name", "verdict", "verdict_change"]
    for name in TREND_QUANTITIES:
        columns += [name, f"{name}_lo", f"{name}_hi", f"{name}_change"]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for gearbox, members in sorted(trends.items()):
        for row in members:
            cells = {c: row.get(c) for c in columns}
            cells["gearbox"] = gearbox
            writer.writerow({k: "" if v is None else v for k, v in cells.items()})
    return buffer.getvalue()
