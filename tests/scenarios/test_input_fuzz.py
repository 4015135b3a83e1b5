"""Property-based hardening of the other inputs (issue 23): ``--encoder`` calibration files,
batch manifests, sweep grids and the batch table ``trend`` reads (Hypothesis).

Each generated input must be taken (a calibration, batch items, grid points, a trend) or
refused with one ``ValueError`` line of bounded length that echoes no more than a short piece
of the input; never another exception (an internal error on the command line).

The normal suite runs a few dozen examples per input, derandomized. Set
``PLANETIAS_INPUT_FUZZ_EXAMPLES=N`` to run N per input (randomized) in the ``slow`` tests, e.g.
``PLANETIAS_INPUT_FUZZ_EXAMPLES=10000 python -m pytest tests/scenarios/test_input_fuzz.py -m
slow -p no:cacheprovider``; the counts go to ``PLANETIAS_INPUT_FUZZ_REPORT=FILE`` (JSON).
"""

from __future__ import annotations

import copy
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planetias.scenarios.batch.manifest import COLUMNS, check_items, read_manifest
from planetias.scenarios.batch.sweep_grid import check_grid_values, grid_points, parse_grid
from planetias.scenarios.batch.table import COLUMNS as TABLE_COLUMNS
from planetias.scenarios.batch.table import read_table
from planetias.scenarios.batch.trend import gearbox_trends, trend_changes, trend_csv
from planetias.scenarios.recordings.encoder_calibration_file import read_encoder_calibration
from planetias.scenarios.recordings.recording_io import Recording, write_recording

FOLDER = Path(tempfile.mkdtemp(prefix="planetias-input-fuzz-"))
PPR = 16
LONGEST_MESSAGE = 400
STATS: dict = {}

EXAMPLES = int(os.environ.get("PLANETIAS_INPUT_FUZZ_EXAMPLES", "0"))
QUICK = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
MANY = settings(QUICK, max_examples=EXAMPLES or 300, derandomize=not EXAMPLES)


def _count(kind: str, outcome: str) -> None:
    STATS.setdefault(kind, {}).setdefault(outcome, 0)
    STATS[kind][outcome] += 1


def _one_line(error: ValueError, kind: str) -> None:
    message = str(error)
    assert "\n" not in message and message.strip(), repr(message)
    assert len(message) <= LONGEST_MESSAGE, message[:500]
    _count(kind, "refused")


# -- JSON values, from ordinary to hostile ------------------------------------------------------
NUMBERS = st.one_of(
    st.integers(-(10**40), 10**40),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 2500, 1e300, -1e300, 1e-300, 2**63, 10**30]),
)
SCALARS = st.one_of(st.none(), st.booleans(), NUMBERS, st.text(max_size=30))
JSON_VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=8), inner, max_size=5)
    ),
    max_leaves=20,
)


def _deep(depth: int) -> str:
    return "[" * depth + "]" * depth


# -- --encoder calibration files ----------------------------------------------------------------
BASE_CALIBRATION = {
    "format": "planetias encoder calibration",
    "version": 1,
    "ppr": PPR,
    "method": "no-load",
    "separated": True,
    "gear_orders": [4],
    "separation_gain": 1.0,
    "residual_ratio": None,
    "line_errors_rad": [0.0] * PPR,
    "line_errors_std_rad": [0.0] * PPR,
}


@st.composite
def calibration_text(draw) -> str:
    """A calibration with a few fields replaced, one line error changed, or text damaged."""
    doc = copy.deepcopy(BASE_CALIBRATION)
    for _ in range(draw(st.integers(0, 3))):
        field = draw(st.sampled_from([*BASE_CALIBRATION, "extra"]))
        if draw(st.booleans()) and isinstance(doc.get(field), list) and len(doc[field]) == PPR:
            doc[field][draw(st.integers(0, PPR - 1))] = draw(JSON_VALUES)
        else:
            doc[field] = draw(JSON_VALUES)
    text = json.dumps(doc, allow_nan=True)
    damage = draw(st.sampled_from(["none", "cut", "deep", "huge", "bytes", "literal"]))
    if damage == "cut":
        text = text[: draw(st.integers(0, len(text)))]
    elif damage == "deep":
        text = text.replace("[4]", _deep(draw(st.integers(30, 100_000))), 1)
    elif damage == "huge":
        text = text.replace('"ppr": 16', f'"ppr": 1{"0" * draw(st.integers(1, 5000))}', 1)
    elif damage == "bytes":
        spot = draw(st.integers(0, len(text)))
        return text[:spot] + draw(st.text(max_size=20)) + text[spot:]
    elif damage == "literal":
        text = text.replace("0.0", draw(st.sampled_from(["1e400", "-1e400", "NaN", "Infinity"])), 1)
    return text


def check_calibration(text: str) -> None:
    path = FOLDER / "calibration.json"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        calibration = read_encoder_calibration(str(path))
    except ValueError as error:
        _one_line(error, "calibration")
        return
    assert calibration.ppr == PPR or 4 <= calibration.ppr
    assert np.isfinite(calibration.line_errors).all()
    assert np.all(np.abs(calibration.line_errors) < math.pi / calibration.ppr)
    _count("calibration", "read")


# -- batch manifests ---------------------------------------------------------------------------
def _recordings() -> list[str]:
    names = []
    theta = np.arange(2 * PPR + 1) * (2 * math.pi / PPR)
    for name in ("r1.csv", "r2.npz"):
        write_recording(FOLDER / name, Recording(0.01 + theta / 18.85, ppr=PPR))
        names.append(name)
    (FOLDER / "folder.csv").mkdir(exist_ok=True)
    fifo = FOLDER / "fifo.csv"
    if not fifo.exists():
        os.mkfifo(fifo)
    return [*names, "folder.csv", "fifo.csv", "missing.csv", "/dev/zero", "../r1.csv"]


RECORDINGS = _recordings()
SETS = st.lists(
    st.one_of(
        st.sampled_from(
            [
                "encoder.ppr=-1",
                "encoder.ppr=2500",
                "operating.load_torque_Nm=60",
                "operating.load_torque_Nm=abc",
                "operating.load_torque_Nm=.nan",
                "simulation.carrier_revolutions=1e9",
                "gearset.teeth.sun=0",
                "condition={}",
                "nonsense",
                "a.b.c=[[[[1]]]]",
            ]
        ),
        st.text(max_size=20),
    ),
    max_size=3,
).map(";".join)
CELLS = {
    "recording": st.one_of(
        st.sampled_from(RECORDINGS[:2]), st.sampled_from(RECORDINGS), st.text(max_size=20)
    ),
    "scenario": st.one_of(
        st.sampled_from(
            [
                "",
                "paper/healthy",
                "realistic/sun_fault",
                "/etc/passwd",
                "/dev/zero",
                "fifo.csv",
                "paper/nothing",
                "r1.csv",
            ]
        ),
        st.text(max_size=15),
    ),
    "set": SETS,
    "gearbox": st.text(max_size=10),
    "time": st.one_of(
        st.sampled_from(["", "2026-12-01", "2026-12-01T10:00", "7.5", "nan", "yesterday"]),
        st.text(max_size=12),
    ),
}


def _csv_cell(text: str) -> str:
    return '"' + text.replace('"', '""') + '"' if any(c in text for c in ',"\n\r') else text


@st.composite
def manifest_text(draw) -> str:
    header = draw(st.lists(st.sampled_from([*COLUMNS, "speed", ""]), min_size=1, max_size=6))
    if draw(st.booleans()):
        header = list(dict.fromkeys(["recording", *header]))
    rows = [",".join(header)]
    for _ in range(draw(st.integers(0, 4))):
        cells = [draw(CELLS.get(name, st.text(max_size=8))) for name in header]
        if draw(st.integers(0, 9)) == 0:
            cells.append(draw(st.text(max_size=5)))
        rows.append(",".join(_csv_cell(c) for c in cells))
    return "\n".join(rows) + draw(st.sampled_from(["\n", "", "\n\n"]))


def check_manifest(text: str) -> None:
    path = FOLDER / "manifest.csv"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        items = read_manifest(str(path), "paper/healthy")  # as --scenario
        check_items(items, str(path))
    except ValueError as error:
        _one_line(error, "manifest")
        return
    for item in items:
        assert Path(item.recording).is_file()
    _count("manifest", "taken")


# -- sweep grids -------------------------------------------------------------------------------
GRID_KEYS = [
    "operating.load_torque_Nm",
    "condition.sun_fault.stiffness_loss",
    "gearset.teeth.sun",
    "encoder.ppr",
    "simulation.carrier_revolutions",
    "nonsense.key",
    "",
]
GRID_VALUES = st.one_of(
    st.sampled_from(
        [
            "abc",
            "-5",
            ".nan",
            ".inf",
            "1e12",
            "0",
            "0.2",
            "60",
            "null",
            "[1]",
            "{}",
            "true",
            "21",
            "2500",
            "1",
        ]
    ),
    st.text(max_size=8),
)


@st.composite
def grid_text(draw) -> list[str]:
    grids = []
    for _ in range(draw(st.integers(1, 2))):
        key = draw(
            st.one_of(
                st.sampled_from(GRID_KEYS[:4]), st.sampled_from(GRID_KEYS), st.text(max_size=10)
            )
        )
        values = draw(st.lists(GRID_VALUES, min_size=0, max_size=4))
        grids.append(f"{key}={','.join(values)}" if draw(st.integers(0, 9)) else key)
    return grids


def check_grid(texts: list[str]) -> None:
    try:
        grids = [parse_grid(text) for text in texts]
        points = grid_points(grids)
        check_grid_values("paper/healthy", (), grids, points)
    except ValueError as error:
        _one_line(error, "grid")
        return
    assert points
    _count("grid", "taken")


# -- the batch table that trend reads --------------------------------------------------------
CELL_VALUES = st.one_of(
    st.sampled_from(
        [
            "",
            "0.3",
            "0.29",
            "nan",
            "inf",
            "-1e308",
            "1e999",
            "abc",
            "True",
            "False",
            "7",
            "2026-12-01",
            "ok",
            "error",
            "x" * 20_000,
        ]
    ),
    st.text(max_size=12),
)


@st.composite
def table_text(draw) -> str:
    columns = list(TABLE_COLUMNS)
    if draw(st.integers(0, 9)) == 0:
        columns.remove(draw(st.sampled_from(["name", "gearbox", "time", "status"])))
    lines = [",".join(columns)]
    for index in range(draw(st.integers(0, 4))):
        cells = {name: "" for name in columns}
        cells.update(
            name=f"r{index}",
            gearbox=draw(st.sampled_from(["WT01", "WT02", ""])),
            status=draw(st.sampled_from(["ok", "error", ""])),
        )
        for _ in range(draw(st.integers(0, 4))):
            cells[draw(st.sampled_from(columns))] = draw(CELL_VALUES)
        lines.append(",".join(_csv_cell(cells[name]) for name in columns))
    text = "\n".join(lines) + "\n"
    if draw(st.integers(0, 9)) == 0:
        return text.encode() + draw(st.binary(max_size=8))
    return text


def check_table(text) -> None:
    path = FOLDER / "results.csv"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        rows = read_table(path)
    except ValueError as error:
        _one_line(error, "table")
        return
    trends = gearbox_trends(rows)
    trend_changes(trends)
    assert trend_csv(trends).startswith("gearbox,")
    _count("table", "trended")


INPUTS = {
    "calibration": (calibration_text, check_calibration),
    "manifest": (manifest_text, check_manifest),
    "grid": (grid_text, check_grid),
    "table": (table_text, check_table),
}


@pytest.mark.parametrize("kind", list(INPUTS))
def test_every_generated_input_is_taken_or_refused_in_one_line(kind):
    strategy, check = INPUTS[kind]
    QUICK(given(strategy())(check))()


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(INPUTS))
def test_many_generated_inputs(kind):
    strategy, check = INPUTS[kind]
    MANY(given(strategy())(check))()
    report = os.environ.get("PLANETIAS_INPUT_FUZZ_REPORT")
    if report:
        Path(report).write_text(json.dumps(STATS, indent=2) + "\n")
