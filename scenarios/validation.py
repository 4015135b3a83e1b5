"""Validation of a parsed scenario document against :mod:`planetias.scenarios.schema`."""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from typing import Any

from .errors import ScenarioError, show_value
from .schema import KEYS, RIGID, SECTIONS, Key, Section, children, expectation

__all__ = ["check_value", "lookup", "unknown_key_message", "validate_document"]


#: Problems spelled out in one message; the rest are counted (a hostile document with
#: thousands of unknown keys must not cost a "did you mean" search each).
MAX_PROBLEMS = 10


def _parent(path: str) -> str:
    return path.rpartition(".")[0]


def _leaf(path: str) -> str:
    return path.rpartition(".")[2]


def _in_range(key: Key, value: float) -> bool:
    return not (
        (key.gt is not None and not value > key.gt)
        or (key.ge is not None and not value >= key.ge)
        or (key.lt is not None and not value < key.lt)
        or (key.le is not None and not value <= key.le)
    )


def check_value(key: Key, value: Any) -> tuple[Any, str | None]:
    """Check one value against its key; return ``(normalised value, problem or None)``."""
    if value is None:
        return None, (None if key.nullable else f"must be {expectation(key)}")
    bad = f"must be {expectation(key)}"
    if key.kind == "int":
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int) or not _in_range(key, value):
            return value, bad
        return value, None
    if key.kind in ("float", "stiffness"):
        if key.kind == "stiffness" and value == RIGID:
            return value, None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return value, bad
        if not math.isfinite(value):
            return value, bad + " (finite)"
        if key.kind == "stiffness":
            return float(value), (None if value >= 0 and _in_range(key, value) else bad)
        return float(value), (None if _in_range(key, value) else bad)
    if key.kind == "floats":
        if not isinstance(value, (list, tuple)):
            return value, bad
        numbers = [v for v in value if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if len(numbers) != len(value) or not all(
            math.isfinite(v) and _in_range(key, v) for v in numbers
        ):
            return value, bad
        return [float(v) for v in value], None
    if key.kind == "bool":
        return value, (None if isinstance(value, bool) else bad)
    if key.kind == "str":
        return value, (None if isinstance(value, str) else bad)
    if isinstance(value, bool) or value not in key.choices:
        close = difflib.get_close_matches(str(value), [str(c) for c in key.choices], n=1)
        hint = f" (did you mean {show_value(close[0])}?)" if close else ""
        return value, bad + hint
    return value, None


def _suggest(path: str) -> str | None:
    """The closest valid dotted key to an unknown ``path`` (difflib), or None."""
    parent, leaf = _parent(path), _leaf(path)
    siblings = children(parent)
    match = difflib.get_close_matches(leaf, siblings, n=1, cutoff=0.6)
    if match:
        return f"{parent}.{match[0]}" if parent else match[0]
    everywhere = [p for p in (*SECTIONS, *KEYS) if p]
    by_leaf = [p for p in everywhere if difflib.get_close_matches(leaf, [_leaf(p)], cutoff=0.8)]
    if by_leaf:
        return " or ".join(by_leaf[:3])
    match = difflib.get_close_matches(path, everywhere, n=1, cutoff=0.7)
    return match[0] if match else None


def unknown_key_message(path: str, value: Any = None, *, with_value: bool = True) -> str:
    """``"a.b = 3: unknown key, did you mean a.c?"`` (one line)."""
    suggestion = _suggest(path)
    if suggestion:
        hint = f"did you mean {suggestion}?"
    else:
        valid = ", ".join(children(_parent(path)))
        hint = f"valid keys here: {valid}"
    head = f"{path} = {show_value(value)}" if with_value else path
    return f"{head}: unknown key, {hint}"


def lookup(path: str, source: str = "--set") -> Key | Section:
    """The :class:`Key` or :class:`Section` at a dotted ``path``.

    Raises
    ------
    ScenarioError
        If no such key exists (naming the closest valid key), or the path runs through a
        leaf key.
    """
    parts = path.split(".")
    for i in range(1, len(parts) + 1):
        prefix = ".".join(parts[:i])
        if prefix in SECTIONS:
            continue
        if prefix in KEYS:
            if i == len(parts):
                return KEYS[prefix]
            raise ScenarioError(
                f"{path}: {prefix} is a value, not a section", source=source, key=prefix
            )
        raise ScenarioError(
            unknown_key_message(prefix, with_value=False), source=source, key=prefix
        )
    return SECTIONS[path]


def _walk(
    mapping: Mapping[Any, Any],
    prefix: str,
    values: dict[str, Any],
    present: set[str],
    problems: dict[str, list[str]],
    note: Any,
) -> None:
    for name, value in mapping.items():
        if len(problems["unknown"]) + len(problems["invalid"]) >= MAX_PROBLEMS:
            problems["more"].append(name)  # not checked: the message is long enough
            continue
        if not isinstance(name, str):
            where = prefix or "the top level"
            problems["unknown"].append(f"{where}: key {show_value(name)} is not a string")
            continue
        path = f"{prefix}.{name}" if prefix else name
        if path in SECTIONS:
            if value is None:
                continue
            if not isinstance(value, Mapping):
                keys = ", ".join(children(path))
                problems["invalid"].append(
                    f"{path} = {show_value(value)}{note(path)}: must be a section "
                    f"(a mapping of {keys})"
                )
                continue
            present.add(path)
            _walk(value, path, values, present, problems, note)
        elif path in KEYS:
            checked, problem = check_value(KEYS[path], value)
            if problem:
                problems["invalid"].append(f"{path} = {show_value(value)}{note(path)}: {problem}")
            values[path] = checked
        else:
            problems["unknown"].append(unknown_key_message(path, value) + note(path))


def _active(present: set[str]) -> set[str]:
    """Sections whose keys apply: present, or absent but not a ``presence`` section."""
    active = {""}
    for path, section in SECTIONS.items():  # parents come before children in the table
        if path and _parent(path) in active and (path in present or not section.presence):
            active.add(path)
    return active


def _nest(flat: dict[str, Any], active: set[str]) -> dict[str, Any]:
    document: dict[str, Any] = {}
    for path in SECTIONS:
        if path and path in active:
            node = document
            for part in path.split("."):
                node = node.setdefault(part, {})
    for path, value in flat.items():
        node = document
        for part in path.split(".")[:-1]:
            node = node.setdefault(part, {})
        node[_leaf(path)] = value
    return document


def validate_document(
    raw: Any, source: str = "<dict>", overridden: frozenset[str] | set[str] = frozenset()
) -> dict[str, Any]:
    """Check a parsed scenario against the schema and fill in the defaults.

    Parameters
    ----------
    raw : object
        The parsed YAML document (should be a mapping).
    source : str
        File name (or ``"<dict>"``) for messages.
    overridden : set of str
        Dotted keys set by ``--set``; their messages say so.

    Returns
    -------
    dict
        The normalised nested document, in the file's units, with every applicable key.

    Raises
    ------
    ScenarioError
        One line naming ``source``, the keys and their values: unknown keys (with the
        closest valid key), wrong types or ranges, or the list of all missing keys.
    """
    if not isinstance(raw, Mapping):
        kind = "empty" if raw is None else f"a {type(raw).__name__}: {show_value(raw)}"
        raise ScenarioError(
            f"the document must be a mapping of sections (schema_version, gearset, ...), "
            f"but it is {kind}",
            source=source,
        )

    def note(path: str) -> str:
        hit = any(
            path == k or path.startswith(k + ".") or k.startswith(path + ".") for k in overridden
        )
        return " (from --set)" if hit else ""

    values: dict[str, Any] = {}
    present: set[str] = {""}
    problems: dict[str, list[str]] = {"unknown": [], "invalid": [], "more": []}
    _walk(raw, "", values, present, problems, note)
    more = f"; {len(problems['more'])} more key(s) not checked" if problems["more"] else ""
    for kind in ("unknown", "invalid"):
        if problems[kind]:
            raise ScenarioError("; ".join(problems[kind][:MAX_PROBLEMS]) + more, source=source)

    active = _active(present)
    missing: list[tuple[str, str]] = []  # (key, why it is needed)
    invalid: list[str] = []
    flat: dict[str, Any] = {}
    for path, key in KEYS.items():
        if _parent(path) in active and not SECTIONS[_parent(path)].alternatives:
            value = values.get(path, key.default)
            if key.kind == "floats" and path not in values:
                value = list(key.default)  # the document holds lists, as YAML and JSON do
            if value is not None or key.nullable or key.required or key.when:
                flat[path] = value
    for path, key in KEYS.items():
        if path not in flat:
            continue
        needed = key.required or (key.when is not None and flat.get(key.when[0]) in key.when[1])
        if not needed:
            continue
        reason = (
            f" (needed for {key.when[0]} = {show_value(flat[key.when[0]])})" if key.when else ""
        )
        if path not in values:
            missing.append((path, reason))
        elif values[path] is None:
            invalid.append(f"{path} = null{note(path)}: must be {expectation(key)}{reason}")
    for path, section in SECTIONS.items():
        if not section.alternatives or path not in active:
            continue
        given = [g for g in section.alternatives if any(f"{path}.{k}" in values for k in g)]
        forms = " or ".join(" and ".join(f"{path}.{k}" for k in g) for g in section.alternatives)
        if len(given) > 1:
            shown = show_value(_subtree(raw, path))
            invalid.append(f"{path} = {shown}{note(path)}: give {forms}, not both")
            continue
        if not given:
            missing.append((forms, ""))
            continue
        for name in given[0]:
            full = f"{path}.{name}"
            if full in values:
                flat[full] = values[full]
            else:
                missing.append((full, ""))
    flat = {p: v for p, v in flat.items() if v is not None or KEYS[p].nullable}
    if invalid:
        raise ScenarioError("; ".join(invalid), source=source)
    if missing:
        label = "key" if len(missing) == 1 else "keys"
        raise ScenarioError(f"missing required {label}: {_group(missing)}", source=source)
    return _nest(flat, active)


def _group(missing: list[tuple[str, str]]) -> str:
    """``a, b (needed for k = 'x'), c``: one reason after the run of keys it applies to."""
    parts = []
    for i, (path, reason) in enumerate(missing):
        last_of_run = i + 1 == len(missing) or missing[i + 1][1] != reason
        parts.append(path + (reason if last_of_run else ""))
    return ", ".join(parts)


def _subtree(raw: Mapping[str, Any], path: str) -> dict[str, Any]:
    node: Any = raw
    for part in path.split("."):
        node = node.get(part, {}) if isinstance(node, Mapping) else {}
    return dict(node) if isinstance(node, Mapping) else {}
