"""Strict, safe YAML reading for scenario files and ``--set`` values.

:class:`StrictSafeLoader` is PyYAML's ``SafeLoader`` (no Python tags, no code execution) with
two changes that make hand-written scenario files less surprising:

* a number in exponent notation without a dot (``5e8``) is a float, as in YAML 1.2 (plain
  ``SafeLoader`` reads it as the string ``'5e8'``);
* a key repeated in one mapping is an error, not a silent overwrite;
* a hostile document is refused before it costs anything: more than :data:`MAX_BYTES` of
  text, nesting deeper than :data:`MAX_DEPTH`, more than :data:`MAX_ALIASES` aliases, or more
  than :data:`MAX_NODES` nodes once the aliases are expanded (a "billion laughs" alias bomb
  of 1 kB expands to 10**9 nodes). A scenario file is about 6 kB, 4 levels deep and has no
  aliases, so the limits are far from anything real.

Every problem becomes a one-line :class:`~planetias.scenarios.schema.ScenarioError` with the
file name and the line and column.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml
from yaml.composer import ComposerError
from yaml.constructor import ConstructorError

from .errors import ScenarioError

__all__ = [
    "MAX_ALIASES",
    "MAX_BYTES",
    "MAX_DEPTH",
    "MAX_NODES",
    "StrictSafeLoader",
    "load_yaml_file",
    "load_yaml_text",
    "parse_scalar",
]

MAX_BYTES = 32 * 1024
"""Largest scenario file or ``--set`` value read [bytes] (the shipped files are about 6 kB)."""

MAX_DEPTH = 32
"""Deepest nesting of collections, aliases expanded (a scenario has 4 levels)."""

MAX_ALIASES = 100
"""Most aliases (``*name``) in one document."""

MAX_NODES = 10_000
"""Most nodes in one document once its aliases are expanded (a scenario has about 200)."""


class _LimitExceeded(Exception):
    def __init__(self, message: str, mark: Any = None):
        super().__init__(message)
        self.mark = mark


class StrictSafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with YAML 1.2 exponent floats, duplicate-key detection and limits.

    The nesting depth and the alias count are checked while the document is composed (before
    any Python object is built), the expanded size once the node graph is complete.
    """

    def __init__(self, stream: Any):
        super().__init__(stream)
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        """Compose one node, refusing too deep a nesting or too many aliases."""
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise _LimitExceeded(
                    f"more than {MAX_ALIASES} aliases (*name) in one document",
                    self.peek_event().start_mark,
                )
            return super().compose_node(parent, index)
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise _LimitExceeded(
                f"nested deeper than {MAX_DEPTH} levels", self.peek_event().start_mark
            )
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_document(self) -> Any:
        """Compose the document and check its size with the aliases expanded."""
        node = super().compose_document()
        _check_expanded(node)
        return node

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        """Build a mapping, rejecting a key that occurs twice."""
        self.flatten_mapping(node)
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:
                continue  # unhashable: the base class reports it
            if duplicate:
                raise ConstructorError(
                    "while constructing a mapping",
                    node.start_mark,
                    f"found duplicate key {key!r}",
                    key_node.start_mark,
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _check_expanded(root: Any) -> None:
    """Refuse a node graph whose aliases expand to more than MAX_NODES nodes or MAX_DEPTH.

    Each distinct node is visited once (aliases share nodes), without recursion.
    """
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    stack: list[tuple[Any, bool]] = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if key in size and not children_done:
            continue
        if isinstance(node, yaml.SequenceNode):
            kids = list(node.value)
        elif isinstance(node, yaml.MappingNode):
            kids = [item for pair in node.value for item in pair]
        else:
            kids = []
        if not children_done:
            size[key] = -1  # in progress
            stack.append((node, True))
            stack.extend((kid, False) for kid in kids if id(kid) not in size)
            continue
        if any(size[id(kid)] < 0 for kid in kids):
            raise _LimitExceeded(
                "an alias refers to a collection that contains it", node.start_mark
            )
        size[key] = 1 + sum(size[id(kid)] for kid in kids)
        depth[key] = 1 + max((depth[id(kid)] for kid in kids), default=0)
        if size[key] > MAX_NODES:
            raise _LimitExceeded(
                f"more than {MAX_NODES} nodes once its aliases are expanded (an alias bomb?)",
                node.start_mark,
            )
        if depth[key] > MAX_DEPTH:
            raise _LimitExceeded(
                f"nested deeper than {MAX_DEPTH} levels once its aliases are expanded",
                node.start_mark,
            )


StrictSafeLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _one_line_yaml_error(error: yaml.YAMLError, source: str) -> ScenarioError:
    mark = getattr(error, "problem_mark", None) or getattr(error, "context_mark", None)
    where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark is not None else source
    problem = getattr(error, "problem", None) or str(error)
    context = getattr(error, "context", None)
    if isinstance(error, ConstructorError) and "could not determine a constructor" in problem:
        tag = problem.rpartition("tag ")[2]
        return ScenarioError(
            f"unsupported YAML tag {tag}: scenario files are plain YAML (safe loader)",
            source=where,
        )
    text = f"{context}: {problem}" if context else problem
    return ScenarioError(f"YAML syntax error: {text}", source=where)


def load_yaml_text(text: str, source: str = "<string>") -> Any:
    """Parse YAML ``text`` with :class:`StrictSafeLoader`.

    Raises
    ------
    ScenarioError
        On a syntax error, an unsafe or unknown tag, a duplicate key, or several documents;
        the message gives ``source:line:column``.
    """
    if len(text) > MAX_BYTES:
        raise ScenarioError(
            f"is {len(text)} characters long, more than the {MAX_BYTES} a scenario may have",
            source=source,
        )
    try:
        return yaml.load(text, Loader=StrictSafeLoader)  # a SafeLoader subclass: no Python tags
    except _LimitExceeded as error:
        mark = error.mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark is not None else source
        raise ScenarioError(f"refused: {error}", source=where) from None
    except RecursionError:
        raise ScenarioError(f"nested too deeply (limit {MAX_DEPTH})", source=source) from None
    except ComposerError as error:
        if "expected a single document" in str(error):
            raise ScenarioError(
                "the file holds several YAML documents ('---'); a scenario is one",
                source=source,
            ) from None
        raise _one_line_yaml_error(error, source) from None
    except yaml.YAMLError as error:
        raise _one_line_yaml_error(error, source) from None


def load_yaml_file(path: Path, source: str | None = None) -> Any:
    """Read and parse a UTF-8 YAML file; every failure is a one-line ScenarioError."""
    from .recordings.input_files import InputFileError, read_input_bytes

    source = source or str(path)
    try:
        data = read_input_bytes(path, "scenario", MAX_BYTES)
    except FileNotFoundError:
        raise ScenarioError("no such file", source=source) from None
    except InputFileError as error:
        reason = str(error).partition(": ")[2]
        if "more than the" in reason:
            reason = f"is larger than the {MAX_BYTES} bytes a scenario file may have"
        raise ScenarioError(reason, source=source) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ScenarioError(
            f"is not UTF-8 text (byte {error.start}: {data[error.start : error.start + 1]!r})",
            source=source,
        ) from None
    return load_yaml_text(text, source)


def parse_scalar(text: str, source: str = "--set") -> Any:
    """Parse one ``--set`` value as YAML: ``0.2`` -> float, ``true`` -> bool, ``null`` -> None."""
    return load_yaml_text(text, source)
