"""The grid of a sweep: ``--grid KEY=V1,V2,...`` options and the points they span.

Each ``--grid`` names one scenario key (any key ``--set`` accepts) and its values, separated
by commas (so a value cannot itself hold a comma: lists are out). The points are the
Cartesian product of the grids, the last grid varying fastest; each point is a tuple of
``KEY=VALUE`` overrides applied after the command's ``--set``. A point's name is its index
and values (``p003-operating.load_torque_Nm=60``, characters outside ``[A-Za-z0-9._=-]``
replaced), stable from one run to the next of the same grid.
"""

from __future__ import annotations

import itertools
import re

from ..errors import one_line
from ..recordings.input_files import shown

__all__ = ["GridError", "check_grid_values", "grid_points", "parse_grid", "point_name"]

#: Most points a sweep may have (a typo such as 1e4 values would otherwise queue them all).
MAX_POINTS = 10_000

#: Up to this many points, every point's scenario is built before any work (a gear set
#: whose tooth counts only mesh in combination); beyond it, each value on its own.
_JOINTLY = 64


class GridError(ValueError):
    """A ``--grid`` that cannot be used, one line echoing it (a newline of the grid escaped)."""

    def __init__(self, message: str):
        super().__init__(one_line(message))


def parse_grid(text: str) -> tuple[str, list[str]]:
    """``"KEY=V1,V2"`` as ``(KEY, ["V1", "V2"])``, the key and every value checked.

    Raises
    ------
    GridError
        No ``=``, an empty value, a value repeated, or a key or value ``--set`` refuses.
    """
    from ..overrides import parse_override

    key, equals, values = text.partition("=")
    key = key.strip()
    if not equals or not key:
        raise GridError(
            f"--grid {shown(text)}: expected KEY=V1,V2,..., e.g. operating.load_torque_Nm=50,75"
        )
    items = [v.strip() for v in values.split(",")]
    if not values.strip() or any(not v for v in items):
        raise GridError(f"--grid {shown(text)}: an empty value (values are separated by commas)")
    twice = sorted({v for v in items if items.count(v) > 1})
    if twice:
        raise GridError(f"--grid {shown(text)}: {', '.join(twice)[:60]} given twice")
    for value in items:
        try:
            parse_override(f"{key}={value}")
        except ValueError as error:
            raise GridError(f"--grid {shown(text)}: {error}") from None
    return key, items


def grid_points(grids: list[tuple[str, list[str]]]) -> list[tuple[str, ...]]:
    """Every point of the grids: tuples of ``KEY=VALUE``, the last grid fastest.

    Raises
    ------
    GridError
        A key given by two grids, or more than :data:`MAX_POINTS` points.
    """
    keys = [k for k, _ in grids]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise GridError(f"--grid {', '.join(twice)}: the same key in two grids")
    count = 1
    for _, values in grids:
        count *= len(values)
    if count > MAX_POINTS:
        raise GridError(f"the grids span {count} points, more than {MAX_POINTS}")
    axes = [[f"{k}={v}" for v in values] for k, values in grids]
    return [tuple(point) for point in itertools.product(*axes)]


def point_name(index: int, point: tuple[str, ...]) -> str:
    """The point's name for its result file (index and values)."""
    parts = []
    for override in point:
        key, _, value = override.partition("=")
        parts.append(f"{key.rpartition('.')[2]}={value}")
    text = "-".join(parts)
    return f"p{index:03d}-" + re.sub(r"[^A-Za-z0-9._=-]", "_", text)[:80]


def check_grid_values(
    scenario, overrides, grids: list[tuple[str, list[str]]], points: list[tuple[str, ...]]
) -> None:
    """Build the scenario of every grid value before any work, as the points will: each
    value with the command's ``--set`` (and every point, for a grid of at most 64 points),
    so that a value the schema refuses (``abc``, ``-5``, ``.nan`` for a load) is bad input
    here, not an error row after the work.

    Raises
    ------
    GridError
        ``--grid KEY=...: VALUE: what the loader says`` (one line).
    """
    from ..loader import load_scenario

    base = tuple(overrides)
    for key, values in grids:
        for value in values:
            try:
                load_scenario(scenario, [*base, f"{key}={value}"])
            except ValueError as error:  # ScenarioError names the key, the value and the range
                grid = shown(f"{key}={','.join(values)}")
                raise GridError(f"--grid {grid}: {shown(value)}: {error}") from None
    if len(points) <= _JOINTLY:
        for point in points:
            try:
                load_scenario(scenario, [*base, *point])
            except ValueError as error:
                raise GridError(f"--grid point {shown(', '.join(point))}: {error}") from None
