"""The scenario file's schema (``schema_version: 1``) as a declarative table.

Every leaf key of a scenario file is one row of :data:`KEYS`: its dotted path, its type, the
unit in the file (the unit is also part of the key's name) with the factor that converts it to
SI, its range, its default and whether it is required. Every section is one row of
:data:`SECTIONS`. :func:`planetias.scenarios.validation.validate_document` checks a parsed
file against the two tables and returns the normalised document (defaults filled in, still in
the file's units); the loader (:mod:`planetias.scenarios.loader`) converts it to SI once.

To extend the schema (an ``estimation`` section, say), add a :class:`Section` row and its
:class:`Key` rows to :data:`~.schema_table.TABLE` (``scenarios/schema_table.py``), then read
them in the loader (or in the consumer, from ``Scenario.document``); validation, messages,
``--set`` and ``planetias keys`` follow.

Semantics
---------
* A key absent from the file takes its default; a key marked ``required`` must be given.
  ``when=(other_key, values)`` makes a key required only while ``other_key`` has one of
  ``values`` (e.g. the constant mesh stiffnesses when ``mesh_stiffness.method: constant``).
* A section marked ``presence`` means something by being there: ``condition.sun_fault``
  absent (or null) is a healthy sun; present, its required keys must be given. Other
  sections absent take their defaults.
* A section with ``alternatives`` needs exactly one group of its keys (a shaft is given by
  its dimensions, Eq. 5, or by its stiffness).
"""

from __future__ import annotations

import math
from typing import Any

from .errors import ScenarioError, show_value
from .schema_types import RIGID, SCHEMA_VERSION, Key, Section

__all__ = [
    "KEYS",
    "RIGID",
    "SCHEMA_VERSION",
    "SECTIONS",
    "Key",
    "ScenarioError",
    "Section",
    "children",
    "describe_keys",
    "expectation",
    "to_si",
]

from .schema_table import TABLE

KEYS: dict[str, Key] = {row.path: row for row in TABLE if isinstance(row, Key)}
"""Every leaf key, by dotted path, in file order."""

SECTIONS: dict[str, Section] = {row.path: row for row in TABLE if isinstance(row, Section)}
"""Every section, by dotted path (``""`` is the document)."""


def _parent(path: str) -> str:
    return path.rpartition(".")[0]


def _leaf(path: str) -> str:
    return path.rpartition(".")[2]


_CHILDREN: dict[str, list[str]] = {}
for _path in (*SECTIONS, *KEYS):
    if _path:
        _CHILDREN.setdefault(_parent(_path), []).append(_leaf(_path))


def children(path: str) -> list[str]:
    """Names of the keys and sections directly inside section ``path`` (``""``: top level)."""
    return list(_CHILDREN.get(path, []))


def _range_text(key: Key) -> str:
    def show(bound: float | None) -> str | None:
        if bound is None:
            return None
        return f"{bound:d}" if key.kind == "int" else f"{bound:g}"  # counts exactly

    lower = show(key.gt if key.gt is not None else key.ge)
    upper = show(key.lt if key.lt is not None else key.le)
    if lower is not None and upper is not None:
        return (
            f"in {'(' if key.gt is not None else '['}{lower}, {upper}"
            f"{')' if key.lt is not None else ']'}"
        )
    if lower is not None:
        return f"{'>' if key.gt is not None else '>='} {lower}"
    if upper is not None:
        return f"{'<' if key.lt is not None else '<='} {upper}"
    return ""


def expectation(key: Key) -> str:
    """What a valid value of ``key`` looks like, e.g. 'a positive integer'."""
    if key.kind == "int":
        if key.ge == 1 and key.le is None and key.lt is None:
            return "a positive integer"
        if key.ge == 0 and key.le is None and key.lt is None:
            return "a non-negative integer"
        return f"an integer {_range_text(key)}".rstrip()
    if key.kind == "float":
        return f"a number {_range_text(key)}".rstrip()
    if key.kind == "floats":
        return f"a list of numbers {_range_text(key)}, one per planet".replace("  ", " ")
    if key.kind == "stiffness":
        upper = f" and <= {key.le:g}" if key.le is not None else ""
        return f"a number >= 0{upper} or '{RIGID}'"
    if key.kind == "bool":
        return "true or false"
    if key.kind == "str":
        return "a string"
    return "one of " + ", ".join(show_value(c) for c in key.choices)


def to_si(path: str, value: Any) -> Any:
    """Convert a validated value of key ``path`` from the file's unit to SI."""
    key = KEYS[path]
    if key.kind == "floats" and value is not None:
        return tuple(v * key.si for v in value)
    if value is None or key.kind not in ("float", "stiffness"):
        return value
    if value == RIGID:
        return math.inf
    return value * key.si


def describe_keys() -> list[dict[str, str]]:
    """Rows describing every key (path, type, unit, default, requirement, range, doc)."""
    rows = []
    for path, key in KEYS.items():
        if key.required:
            need = "required"
        elif key.when:
            need = f"if {key.when[0]} = {', '.join(show_value(v) for v in key.when[1])}"
        else:
            need = f"default {show_value(key.default)}"
        section = SECTIONS[_parent(path)]
        if section.presence:
            need += f" (when {section.path} is given)"
        rows.append(
            {
                "key": path,
                "expects": expectation(key) + (" or null" if key.nullable else ""),
                "unit": key.unit,
                "need": need,
                "doc": key.doc,
            }
        )
    return rows
