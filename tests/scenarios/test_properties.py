"""Property-based tests (Hypothesis) of the scenario loader and ``--set`` (issue 10).

Generated scenario documents (the shipped file with keys changed, removed or added, values
of every type and size, and YAML token soup) and generated ``--set`` overrides go through
``planetias scenario``: each must give a valid scenario (exit 0) or one line on stderr with
exit 2, never a traceback, an internal error or a warning (warnings are errors in the suite).

Two runs: a quick one in the normal suite (profile ``planetias-quick``, 150 examples each)
and a slow-marked one (profile ``planetias-long``, ``PLANETIAS_HYPOTHESIS_EXAMPLES``
examples each, default 800). Both are derandomized (seeded) and keep no example database.
The slowest example is printed by the long run; its time is not asserted here (wall-time
checks are flaky on a shared machine): the issue's 10,000-document run and its slowest
refusal are recorded in the issue's report.
"""

from __future__ import annotations

import contextlib
import copy
import gc
import io
import os
import tempfile
import time
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planetias import cli
from planetias.scenarios.loader import shipped_scenarios
from planetias.scenarios.schema import KEYS, SECTIONS

settings.register_profile(
    "planetias-quick",
    max_examples=150,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "planetias-long",
    max_examples=int(os.environ.get("PLANETIAS_HYPOTHESIS_EXAMPLES", "800")),
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
QUICK = settings.get_profile("planetias-quick")
LONG = settings.get_profile("planetias-long")

BASE = yaml.safe_load(shipped_scenarios()["paper/sun_fault"].read_text(encoding="utf-8"))
PATHS = sorted(p for p in (*KEYS, *SECTIONS) if p)

# -- strategies ---------------------------------------------------------------------------------
_TRICKY = ["rigid", "paper", "cvodes", "potential_energy", "1e300", "-0", ".inf", "~", "0x1F",
           "1_000", "5e8", "null", "yes", "NaN", "", " ", "\x00", "é", "2500"]  # fmt: skip
scalars = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e4, max_value=1e4),
    st.booleans(),
    st.none(),
    st.text(max_size=12),
    st.sampled_from(_TRICKY),
)
values = st.recursive(
    scalars,
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.dictionaries(st.text(max_size=8) | st.sampled_from(PATHS), inner, max_size=4)
    ),
    max_leaves=8,
)
names = st.one_of(
    st.sampled_from(sorted({p.rpartition(".")[2] for p in PATHS})),
    st.text(max_size=10),
    st.integers(-5, 5),
)


def _get(document, path: str):
    node = document
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return None, None
        parent, node = node, node[part]
    return parent, path.rpartition(".")[2]


@st.composite
def mutated_documents(draw):
    """The shipped sun_fault document with 1-4 keys set, removed or added."""
    document = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        path = draw(st.sampled_from(PATHS))
        action = draw(st.sampled_from(["set", "set", "delete", "add"]))
        parent, leaf = _get(document, path)
        if action == "set" and parent is not None:
            parent[leaf] = draw(values)
        elif action == "delete" and parent is not None:
            del parent[leaf]
        elif action == "add":
            node = _get(document, path)[0] if "." in path else document
            if isinstance(node, dict):
                node[draw(names)] = draw(values)
    return yaml.safe_dump(document, allow_unicode=True)


NUMERIC = sorted(p for p, k in KEYS.items() if k.kind in ("int", "float", "stiffness"))


@st.composite
def near_values(draw, path: str):
    """A number a real scenario might hold for ``path``: the shipped value scaled, or small
    integers for counts (exercises the model's own checks, the mesh and memory checks)."""
    parent, leaf = _get(BASE, path)
    shipped = parent[leaf] if parent is not None else None
    if KEYS[path].kind == "int":
        return draw(st.integers(-2, 150) | st.integers(0, 10**8))
    if isinstance(shipped, (int, float)) and not isinstance(shipped, bool) and shipped:
        return shipped * 10 ** draw(st.floats(-6, 6))
    return draw(st.floats(-10, 1e6))


@st.composite
def perturbed_documents(draw):
    """The shipped sun_fault document with 1-4 numbers changed to plausible values."""
    document = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        path = draw(st.sampled_from(NUMERIC))
        node = document
        for part in path.split(".")[:-1]:
            child = node.get(part)
            node = node.setdefault(part, {}) if not isinstance(child, dict) else child
        node[path.rpartition(".")[2]] = draw(near_values(path))
    return yaml.safe_dump(document, allow_unicode=True)


_TOKENS = ["a:", "gearset:", "teeth:", " ", "  ", "\n", "- ", "[", "]", "{", "}", ",", ":",
           "&x ", "*x", "!!python/object/apply:os.system ", "!!binary ", "!custom ", "'", '"',
           "1e5", "-3", ".nan", "---\n", "...\n", "%YAML 1.1\n", "\t", "# c", "|", ">", "?",
           "<<: *x", "schema_version: 1\n", "\\", "\ufeff", "\r\n"]  # fmt: skip
token_soup = st.lists(st.sampled_from(_TOKENS), max_size=40).map("".join)
documents = st.one_of(mutated_documents(), perturbed_documents(), token_soup, st.text(max_size=200))


def _value_text(value) -> str:
    text = yaml.safe_dump(value, default_flow_style=True, width=10**6, allow_unicode=True)
    return text.removesuffix("\n").removesuffix("\n...").strip()


@st.composite
def numeric_overrides(draw):
    path = draw(st.sampled_from(NUMERIC))
    return f"{path}={draw(near_values(path))!r}"


overrides = st.one_of(
    numeric_overrides(),
    numeric_overrides(),
    st.builds(lambda k, v: f"{k}={v}", st.sampled_from(PATHS), values.map(_value_text)),
    st.builds(lambda k, v: f"{k}={v}", st.sampled_from(PATHS), st.text(max_size=30)),
    st.builds(lambda k, v: f"{k}={v}", st.text(max_size=20), token_soup),
    st.text(max_size=40),
)

# -- the property ---------------------------------------------------------------------------------
SLOWEST: dict[str, tuple[float, float, float, str]] = {}  # label: (CPU, GC, wall [s], example)
_GC = {"seconds": 0.0, "start": 0.0}


def _gc_clock(phase: str, info: dict) -> None:
    """Time spent in the garbage collector (a full collection over everything Hypothesis has
    built can pause any example for a second)."""
    if phase == "start":
        _GC["start"] = time.process_time()
    else:
        _GC["seconds"] += time.process_time() - _GC["start"]


def _check(argv: list[str], label: str, shown: str) -> None:
    out, err = io.StringIO(), io.StringIO()
    start, start_cpu, start_gc = time.perf_counter(), time.process_time(), _GC["seconds"]
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    cpu, wall = time.process_time() - start_cpu, time.perf_counter() - start
    in_gc = _GC["seconds"] - start_gc
    if cpu - in_gc > SLOWEST.get(label, (0.0, 0.0, 0.0, ""))[0]:  # CPU: the machine is shared
        SLOWEST[label] = (cpu - in_gc, in_gc, wall, f"exit {code}: {shown[:120]!r}")
    text = err.getvalue()
    assert code in (0, 2), (code, text, shown)
    assert "Traceback" not in text and "internal error" not in text, text
    if code == 2:
        assert text.startswith("planetias: error: ") and text.count("\n") == 1, text
        assert out.getvalue() == ""
    else:
        assert " valid (" in out.getvalue().splitlines()[0]


def _document_property(text: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "generated.yaml"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        _check(["scenario", str(path)], "document", text)


def _override_property(texts: list[str]) -> None:
    argv = ["scenario", "paper/sun_fault"]
    for text in texts:
        argv += ["--set", text]
    _check(argv, "override", " ".join(texts))


@QUICK
@given(documents)
def test_generated_documents_load_or_are_refused_in_one_line(text):
    _document_property(text)


@QUICK
@given(st.lists(overrides, min_size=1, max_size=3))
def test_generated_overrides_load_or_are_refused_in_one_line(texts):
    _override_property(texts)


@pytest.mark.slow
@LONG
@given(documents)
def test_many_generated_documents(text):
    _document_property(text)


@pytest.mark.slow
@LONG
@given(st.lists(overrides, min_size=1, max_size=3))
def test_many_generated_overrides(texts):
    _override_property(texts)


def setup_module(module) -> None:
    with contextlib.redirect_stdout(io.StringIO()):
        cli.main(["keys"])  # import the command modules once, outside the timings
    gc.callbacks.append(_gc_clock)


def teardown_module(module) -> None:
    gc.callbacks.remove(_gc_clock)
    for label, (cpu, in_gc, wall, example) in SLOWEST.items():
        print(
            f"\nslowest generated {label}: {cpu * 1e3:.1f} ms CPU outside the garbage "
            f"collector (+{in_gc * 1e3:.1f} ms in it), {wall * 1e3:.1f} ms wall ({example})"
        )
