"""``planetias sweep``: the grid, and a small sweep run and rerun."""

from __future__ import annotations

import csv

import pytest

from planetias.cli import main
from planetias.scenarios.batch.sweep_grid import GridError, grid_points, parse_grid, point_name


def test_the_grids_multiply_the_last_fastest():
    grids = [parse_grid("operating.load_torque_Nm=50,75"), parse_grid("encoder.ppr=1000, 2500")]
    points = grid_points(grids)
    assert points == [
        ("operating.load_torque_Nm=50", "encoder.ppr=1000"),
        ("operating.load_torque_Nm=50", "encoder.ppr=2500"),
        ("operating.load_torque_Nm=75", "encoder.ppr=1000"),
        ("operating.load_torque_Nm=75", "encoder.ppr=2500"),
    ]
    assert point_name(3, points[3]) == "p003-load_torque_Nm=75-ppr=2500"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("operating.load_torque_Nm", "expected KEY=V1,V2"),
        ("operating.load_torque_Nm=50,,75", "an empty value"),
        ("operating.load_torque_Nm=50,50", "50 given twice"),
        ("operating.lode=50", "unknown key"),
    ],
)
def test_a_bad_grid_is_one_line_echoing_it(text, message):
    with pytest.raises(GridError) as info:
        parse_grid(text)
    assert str(info.value).startswith(f"--grid {text!r}") and message in str(info.value)


def test_the_same_key_twice_is_refused():
    grid = parse_grid("encoder.ppr=1000,2500")
    with pytest.raises(GridError, match="the same key in two grids"):
        grid_points([grid, grid])


@pytest.mark.slow
def test_a_sweep_over_the_fault_simulates_diagnoses_and_resumes(tmp_path, capsys):
    argv = ["sweep", "paper/sun_fault", "--set", "simulation.carrier_revolutions=2",
            "--grid", "condition.sun_fault.stiffness_loss=0.0,0.3", "--out", str(tmp_path),
            "--workers", "0"]  # fmt: skip
    assert main(argv) == 0
    with open(tmp_path / "results.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert [r["name"] for r in rows] == ["p000-stiffness_loss=0.0", "p001-stiffness_loss=0.3"]
    assert [r["condition"] for r in rows] == ["healthy", "localized fault"]  # the simulated
    assert [r["verdict"] for r in rows] == ["healthy", "localized fault"]  # the diagnosed
    captured = capsys.readouterr()
    assert "stiffness_loss=0.0: healthy" in captured.out
    assert "stiffness_loss=0.3: localized fault" in captured.out
    assert (tmp_path / "sweep.png").read_bytes()[:4] == b"\x89PNG"
    assert main(argv) == 0
    assert "sweep: 2 already done, skipped" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("grid", "expect"),
    [
        ("operating.load_torque_Nm=abc,def", "'abc': "),
        ("operating.load_torque_Nm=50,-5", "'-5': "),
        ("operating.load_torque_Nm=.nan", "= nan (from --set): must be a number in [0, 1e+07]"),
        ("gearset.teeth.sun=21,0", "gearset.teeth.sun = 0 (from --set)"),
    ],
)
def test_every_grid_value_is_checked_before_any_work(tmp_path, capsys, grid, expect):
    import time

    start = time.process_time()
    code = main(["sweep", "paper/healthy", "--grid", grid, "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and expect in err, err
    assert "healthy.yaml: " in err and "must be " in err
    assert time.process_time() - start < 2.0
    assert list(tmp_path.iterdir()) == []  # no results/ folder, nothing
