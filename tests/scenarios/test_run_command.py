"""`planetias run` and `planetias modes`: outputs, and every kind of bad input or failure."""

import json

import numpy as np
import pytest

from planetias.cli import main

SHORT = ["--set", "simulation.carrier_revolutions=0.25"]


def run(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.slow
def test_run_writes_summary_ias_and_figure(tmp_path, capsys):
    out = tmp_path / "out"
    code, stdout, err = run(["run", "paper/sun_fault", "--out", str(out), "--json", *SHORT], capsys)
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary == json.loads(stdout)
    for key in (
        "kurtosis_raw",
        "kurtosis_reconstructed",
        "ser",
        "abnormal_order",
        "floquet_max_abs",
        "torque_balance",
        "mean_speeds_rad_per_s",
        "timings_s",
    ):
        assert key in summary
    assert summary["abnormal_order"] == 12.0
    assert len(summary["ser"]) == 3
    assert summary["floquet_max_abs"] < 1.0
    assert abs(summary["carrier_speed_relative_error"]) < 1e-9
    data = np.load(out / "ias.npz")
    assert data["carrier_angle_rad"].size == 625
    assert np.isclose(data["carrier_ias_fluctuation_rad_per_s"].mean(), 0.0, atol=1e-12)
    assert (out / "carrier_ias.png").stat().st_size > 1000
    assert not list(out.glob(".planetias-tmp-*"))  # no staging left behind


@pytest.mark.parametrize(
    "override, fragment",
    [
        ("operating.input_speed_rpm=0", "input_speed"),
        ("operating.input_speed_rpm=-900", "input_speed"),
        ("simulation.rtol=1", "rtol"),
        ("simulation.integrator=rk4", "integrator"),
    ],
)
def test_bad_input_is_one_line_exit_2(override, fragment, tmp_path, capsys):
    out = tmp_path / "out"
    code, _, err = run(["run", "paper/healthy", "--out", str(out), "--set", override], capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert fragment in err
    assert not out.exists() or not any(out.iterdir())


def test_unstable_orbit_fails_with_exit_1_and_no_output(tmp_path, capsys):
    out = tmp_path / "out"
    stiff = "model.planet_pin_stiffness_N_per_m=3.8e8"
    code, _, err = run(["run", "paper/healthy", "--out", str(out), "--set", stiff], capsys)
    assert code == 1
    *progress, error = err.strip().splitlines()  # progress lines, off a terminal, then one
    assert error.startswith("planetias: error: ") and "unstable" in error
    assert not any(line.startswith("planetias:") for line in progress)
    assert "planet_pin_stiffness" in err  # says what to change
    assert not out.exists() or not any(out.iterdir())


def test_modes_json_keys(capsys):
    code, stdout, err = run(["modes", "validation/kahraman_fixed_ring", "--json"], capsys)
    assert code == 0, err
    report = json.loads(stdout)
    freqs = report["natural_frequencies_hz"]
    assert freqs == sorted(freqs) and freqs[0] == 0.0
    assert "floquet_max_abs" in report


def test_modes_reports_flutter_with_exit_1(capsys):
    argv = ["modes", "paper/healthy", "--json", "--set", "model.planet_pin_stiffness_N_per_m=2e8"]
    code, stdout, err = run(argv, capsys)
    assert code == 1
    report = json.loads(stdout)
    assert report["flutter"] and not report["stable"] and report["floquet_max_abs"] > 1
    assert "unstable" in err


@pytest.mark.slow
def test_paper_command_writes_report_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "paper"
    argv = ["paper", "--out", str(out), "--quiet", "--set", "simulation.carrier_revolutions=1"]
    code, _, err = run(argv, capsys)
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    for name in ("healthy", "sun_fault", "sun_eccentricity", "sun_fault_eccentricity"):
        assert {"kurtosis_raw", "kurtosis_reconstructed", "ser"} <= set(summary[name])
    assert summary["pattern"]["all_hold"]
    report = (out / "report.md").read_text()
    assert "Table 2" in report and "Table 3" in report and "Table 4" in report
    figures = {p.name for p in (out / "figures").iterdir()}
    assert {"fig09_ias.png", "fig10_order_spectra.png", "fig12_reconstructed.png"} <= figures
