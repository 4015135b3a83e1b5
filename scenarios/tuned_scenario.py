"""A baseline's tuned scenario: the input scenario's YAML with the tuned values in place.

The file is the input scenario's own text (its comments and assumptions kept), with each
tuned value written over its key and commented with its estimate, its standard deviation
and the recordings it came from, the ``--set`` overrides it was tuned under written in,
``name`` and ``description`` saying what it is, and ``baseline.file`` naming the report
(``TUNED.json``) that ``identify`` reads the tuned values' uncertainty from. What the
baseline could not tell is left as it was. The text is edited line by line (block mappings,
the form of every shipped scenario); the result is loaded back and every tuned value
compared with the one intended, so a file that would not say what the baseline found is
never written.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

__all__ = ["SCENARIO_KEYS", "tuned_scenario_text"]

INERTIA_KEYS = {
    "sun_inertia": "gearset.inertias_kg_m2.sun",
    "planet_inertia": "gearset.inertias_kg_m2.planet",
    "ring_inertia": "gearset.inertias_kg_m2.ring",
    "carrier_inertia": "gearset.inertias_kg_m2.carrier",
}

SCENARIO_KEYS = {
    "mesh_damping_ratio": "damping.mesh_ratio",
    "mesh_stiffness_factor": "mesh_stiffness.factor",
    "torsional_damping_ratio": "damping.torsional_ratio",
    "planet_pin_damping_ratio": "damping.planet_pin_ratio",
    "planet_pin_stiffness": "model.planet_pin_stiffness_N_per_m",
    **INERTIA_KEYS,
    "planet_mass": "gearset.masses_kg.planet",
    "sun_shaft_stiffness": "shafts.sun.torsional_stiffness_Nm_per_rad",
    "ring_support_stiffness": "shafts.ring.torsional_stiffness_Nm_per_rad",
    "carrier_shaft_stiffness": "shafts.carrier.torsional_stiffness_Nm_per_rad",
    "sun_bearing_stiffness": "model.bearings.sun_N_per_m",
    "ring_bearing_stiffness": "model.bearings.ring_N_per_m",
    "carrier_bearing_stiffness": "model.bearings.carrier_N_per_m",
    "sun_bearing_damping_ratio": "model.bearings.sun_damping_ratio",
    "ring_bearing_damping_ratio": "model.bearings.ring_damping_ratio",
    "carrier_bearing_damping_ratio": "model.bearings.carrier_damping_ratio",
}
"""The scenario key of every value a baseline may tune (all in SI units already)."""

POSITION_KEY = "gearset.planet_position_error_deg"
"""The key the planets' position errors are written to (a list, one entry a planet, in
degrees): every planet's, the tuned ones' estimates and the others' as they were."""

_LINE = re.compile(r"^(?P<indent> *)(?P<key>[A-Za-z0-9_]+):(?P<rest>.*)$")


def _number(value: float) -> str:
    return f"{float(value):.10g}"


def _split_comment(rest: str) -> tuple[str, str]:
    """A line's value and its comment (a ``#`` outside quotes, after a space)."""
    quote = None
    for i, ch in enumerate(rest):
        if ch in "'\"" and quote is None:
            quote = ch
        elif ch == quote:
            quote = None
        elif ch == "#" and quote is None and (i == 0 or rest[i - 1] == " "):
            return rest[:i].rstrip(), rest[i:]
    return rest.rstrip(), ""


class _Text:
    """The YAML's lines with the dotted path of every mapping key."""

    def __init__(self, text: str):
        self.lines = text.splitlines()
        self._index()

    def _index(self) -> None:
        self.paths: dict[str, int] = {}
        self.indents: dict[str, int] = {}
        stack: list[tuple[int, str]] = []
        for i, line in enumerate(self.lines):
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            match = _LINE.match(line)
            if match is None:
                continue
            indent = len(match["indent"])
            while stack and stack[-1][0] >= indent:
                stack.pop()
            path = ".".join([*(k for _, k in stack), match["key"]])
            self.paths[path] = i
            self.indents[path] = indent
            value, _ = _split_comment(match["rest"])
            if not value.strip():
                stack.append((indent, match["key"]))

    def _block_end(self, path: str) -> int:
        """The line after the last one of ``path``'s block."""
        start = self.paths[path]
        indent = self.indents[path]
        end = start + 1
        for i in range(start + 1, len(self.lines)):
            line = self.lines[i]
            if not line.strip():
                continue
            if len(line) - len(line.lstrip()) <= indent:
                break  # a key or a comment of the parent's level ends the block
            end = i + 1
        return end

    def set(self, path: str, value: str, comment: str = "") -> None:
        """Write ``value`` (YAML text) at ``path``, adding the key (and its sections)."""
        tail = f"  # {comment}" if comment else ""
        if path in self.paths:
            i = self.paths[path]
            match = _LINE.match(self.lines[i])
            _, old = _split_comment(match["rest"])
            tail = tail or (f"  {old}" if old else "")
            self.lines[i] = f"{match['indent']}{match['key']}: {value}{tail}"
            return
        parts = path.split(".")
        for depth in range(len(parts) - 1, 0, -1):
            parent = ".".join(parts[:depth])
            if parent in self.paths:
                break
        else:
            depth, parent = 0, None
        if parent is None:
            at, indent = len(self.lines), 0
        else:
            at, indent = self._block_end(parent), self.indents[parent] + 2
        new = []
        for k, key in enumerate(parts[depth:]):
            last = k == len(parts) - depth - 1
            new.append(" " * (indent + 2 * k) + (f"{key}: {value}{tail}" if last else f"{key}:"))
        self.lines[at:at] = new
        self._index()

    def remove(self, path: str) -> None:
        """Drop ``path``'s line (a scalar key)."""
        if path in self.paths:
            del self.lines[self.paths[path]]
            self._index()

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


def _yaml_value(value) -> str:
    import yaml

    if isinstance(value, float):
        return _number(value)
    dumped = yaml.safe_dump(value, default_flow_style=True, width=1000).strip()
    return dumped.removesuffix("\n...").strip()


def _get(document, path: str):
    node = document
    for part in path.split("."):
        node = node[part]
    return node


def tuned_scenario_text(scenario, result, recordings, report_name: str) -> str:
    """The tuned scenario's YAML text.

    Parameters
    ----------
    scenario : Scenario
        The input scenario (its file is read for the text; its overrides are written in).
    result : BaselineResult
    recordings : sequence of str
        The recordings' names, for the comments.
    report_name : str
        The report's file name (``baseline.file``, relative to the scenario).

    Raises
    ------
    RuntimeError
        The edited text would not load back to the tuned values (never written).
    """
    from .shipped import resolve_scenario

    file, _ = resolve_scenario(scenario.source)
    text = _Text(Path(file).read_text(encoding="utf-8"))
    from .overrides import overridden_keys

    for key in sorted(overridden_keys(scenario.overrides)):
        text.set(key, _yaml_value(_get(scenario.document, key)), "from --set when tuned")
    shown = ", ".join(recordings)
    params = result.parameters
    tuned_names = {v.name for v in result.tuned}
    # every inertia explicit: the disc estimates move with a tuned planet mass otherwise
    for (name, key), value in zip(INERTIA_KEYS.items(), params.gearset.inertias, strict=True):
        if name not in tuned_names:
            text.set(key, _number(value), "kept (the scenario's value, made explicit)")
    positions = [v for v in result.tuned if v.additive]
    if positions:
        errors = params.gearset.position_errors
        said = "; ".join(
            f"{v.name} {_number(math.degrees(v.estimate))} +- "
            f"{math.degrees(v.relative_std):.2g} deg"
            + ("" if v.kind == "tuned" else " (in combination)")
            for v in positions
        )
        was = [_number(math.degrees(e)) for e in scenario.parameters.gearset.position_errors]
        text.set(
            POSITION_KEY,
            "[" + ", ".join(_number(math.degrees(e)) for e in errors) + "]",
            f"tuned by planetias baseline: {said} (scenario [{', '.join(was)}]) from {shown}",
        )
    for v in result.tuned:
        if v.additive:
            continue
        key = SCENARIO_KEYS[v.name]
        if v.name == "planet_pin_stiffness" and scenario.parameters.shafts.planet_pin_stiffnesses:
            key = "model.planet_pin_stiffnesses_N_per_m"
            value = "[" + ", ".join(_number(k) for k in params.shafts.planet_pin_stiffnesses) + "]"
        else:
            value = _number(v.estimate)
        if key.startswith("shafts.") and key.endswith("torsional_stiffness_Nm_per_rad"):
            shaft = key.rsplit(".", 1)[0]
            text.remove(f"{shaft}.diameter_mm")
            text.remove(f"{shaft}.length_mm")
        how = "tuned" if v.kind == "tuned" else "tuned in combination"
        comment = (
            f"{how} by planetias baseline: {_number(v.estimate)} +- "
            f"{100 * v.relative_std:.2g} % (scenario {_number(v.scenario)}) from {shown}"
        )
        text.set(key, value, comment)
    original = scenario.name
    text.set("name", _yaml_value(f"{original} (tuned)"))
    text.set(
        "description",
        _yaml_value(f"{original} tuned by planetias baseline from {shown}"),
    )
    text.set("baseline.file", _yaml_value(report_name), "the baseline's report")
    out = text.text()
    _check(out, result, scenario)
    return out


def _check(text: str, result, scenario) -> None:
    """Load ``text`` back; every tuned value must come out as the baseline found it."""
    from planetias.model.planet_positions import position_error
    from planetias.model.structure import structural_value

    from .loader import scenario_from_dict
    from .yamlio import load_yaml_text

    loaded = scenario_from_dict(load_yaml_text(text, "<tuned>"), source=scenario.source)
    params = loaded.parameters
    for v in result.tuned:
        if v.name == "mesh_damping_ratio":
            got = params.damping.mesh
        elif v.name == "mesh_stiffness_factor":
            got = params.stiffness.factor
        elif v.additive:
            got = position_error(params, v.name)
        else:
            got = structural_value(v.name).get(params)
        if not math.isclose(got, v.estimate, rel_tol=1e-8, abs_tol=1e-12 if v.additive else 0.0):
            raise RuntimeError(
                f"the tuned scenario would give {v.name}={got!r}, not {v.estimate!r}: not written"
            )
