"""``planetias baseline`` and ``planetias.baseline``: the tuned scenario's text, the files,
bad input refused before any work, and identify against the tuned scenario."""

from __future__ import annotations

import json

import numpy as np
import pytest

from planetias.cli import main
from planetias.estimation.baseline_result import BaselineResult, TunedValue
from planetias.model.structure import with_structural_values
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.tuned_scenario import tuned_scenario_text
from planetias.scenarios.yamlio import load_yaml_text


def _result(scenario, values: dict) -> BaselineResult:
    """A baseline result tuning ``values`` (SI), as the fitter would report them."""
    params = with_structural_values(scenario.parameters, values)
    tuned = tuple(
        TunedValue(name, "-", 1.0, value, 0.05, (0.9 * value, 1.1 * value))
        for name, value in values.items()
    )
    return BaselineResult(
        tuned=tuned, untold=(), correlation=np.eye(len(tuned)), records=(), information={},
        chi_square=1.0, degrees_of_freedom=1, converged=True, message="", iterations=1,
        seconds=0.0, parameters=params, floor=0.0,
    )  # fmt: skip


def test_the_tuned_text_keeps_the_file_and_loads_to_the_tuned_values():
    scenario = load_scenario("paper/healthy", ["operating.load_torque_Nm=40"])
    values = {"sun_shaft_stiffness": 9.1e3, "planet_pin_stiffness": 1.3e7, "sun_inertia": 3e-4}
    text = tuned_scenario_text(scenario, _result(scenario, values), ["a.npz"], "t.json")
    # the assumptions' comments are kept, the tuned lines say where they came from
    assert "ASSUMPTION (Eq. 5)" in text and "tuned by planetias baseline" in text
    document = load_yaml_text(text, "<t>")
    assert "diameter_mm" not in document["shafts"]["sun"]  # replaced by the stiffness
    assert document["operating"]["load_torque_Nm"] == 40  # the override written in
    assert document["baseline"]["file"] == "t.json"
    assert document["gearset"]["inertias_kg_m2"]["carrier"] == pytest.approx(
        scenario.parameters.gearset.inertias[3], rel=1e-9
    )  # made explicit: a tuned planet mass must not move the disc estimates


def test_bad_input_is_refused_before_any_work(tmp_path, capsys):
    out = str(tmp_path / "tuned.txt")
    assert main(["baseline", "x.npz", "--scenario", "paper/healthy", "--out", out]) == 2
    assert ".yaml" in capsys.readouterr().err
    out = str(tmp_path / "tuned.yaml")
    code = main(["baseline", "x.npz", "y.npz", "--scenario", "paper/healthy", "--out", out,
                 "--load-torque", "40"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and ("give 2 loads" in err or "x.npz" in err)


def test_identify_refuses_a_tuned_scenario_whose_report_is_missing(tmp_path):
    from planetias.identification import tuned_uncertainty

    scenario = load_scenario("paper/healthy", ["baseline.file=" + str(tmp_path / "no.json")])
    with pytest.raises(FileNotFoundError):
        tuned_uncertainty(scenario)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "something else"}))
    scenario = load_scenario("paper/healthy", [f"baseline.file={bad}"])
    with pytest.raises(ValueError, match="not a baseline report"):
        tuned_uncertainty(scenario)


@pytest.mark.slow
def test_the_command_writes_the_set_and_identify_names_the_baseline(tmp_path, capsys):
    gearbox = ["damping.torsional_ratio=0.03", "gearset.masses_kg.sun=2.6"]
    paths = []
    for load in (40, 75):
        paths.append(str(tmp_path / f"h{load}.npz"))
        sets = [*gearbox, f"operating.load_torque_Nm={load}", "simulation.carrier_revolutions=8",
                "encoder.ias_noise_rad_per_s=0.002"]  # fmt: skip
        argv = ["record", "paper/healthy", "--seed", str(load), "--out", paths[-1], "-q"]
        assert main([*argv, *(a for v in sets for a in ("--set", v))]) == 0
    out = tmp_path / "tuned.yaml"
    code = main(["baseline", *paths, "--scenario", "paper/healthy", "--load-torque", "40,75",
                 "--out", str(out), "-q"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    report = json.loads(out.with_suffix(".json").read_text())
    assert report["format"] == "planetias baseline report"
    assert {"torsional_damping_ratio", "sun_inertia"} <= {v["name"] for v in report["tuned"]}
    assert out.with_suffix(".png").stat().st_size > 1000
    tuned = load_scenario(str(out))
    assert tuned.baseline_file == str(out.with_suffix(".json"))
    assert tuned.parameters.damping.torsional == pytest.approx(0.03, rel=0.15)
    capsys.readouterr()
    assert main(["identify", paths[0], "--scenario", str(out), "--json", "-q"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["verdict"] == "healthy"
    assert document["baseline"]["report"].endswith("tuned.json")


def test_position_errors_are_written_in_degrees_and_their_orders_read_back(tmp_path):
    from planetias.estimation.baseline_result import BaselineResult
    from planetias.model.planet_positions import with_position_errors
    from planetias.scenarios.reports.baseline_report import FORMAT, VERSION, read_baseline_report

    scenario = load_scenario("realistic/healthy")
    errors = {"planet_1_position_error": 7e-4, "planet_2_position_error": -2.5e-4}
    params = with_position_errors(scenario.parameters, errors)
    tuned = tuple(
        TunedValue(n, "rad", 0.0, v, 3e-5, (v - 6e-5, v + 6e-5), note="", additive=True)
        for n, v in errors.items()
    )
    result = BaselineResult(
        tuned=tuned, untold=(), correlation=np.eye(2), records=(), information={},
        chi_square=1.0, degrees_of_freedom=1, converged=True, message="", iterations=1,
        seconds=0.0, parameters=params, floor=0.0,
        position_branches=({"errors_deg": [0.0, -0.0143, 0.0401], "delta_chi_square": 0.2},),
    )  # fmt: skip
    text = tuned_scenario_text(scenario, result, ["a.npz"], "t.json")
    written = load_yaml_text(text, "<t>")["gearset"]["planet_position_error_deg"]
    assert written == pytest.approx([0.0, np.degrees(7e-4), np.degrees(-2.5e-4)], rel=1e-9)
    assert "planet_1_position_error 0.0401" in text  # the comment in degrees
    report = tmp_path / "t.json"
    document = {"format": FORMAT, "version": VERSION, **result.to_dict()}
    report.write_text(json.dumps(document))
    read = read_baseline_report(report)
    assert read["position_branches"] == (pytest.approx(np.radians([0.0, -0.0143, 0.0401])),)
    assert result.uncertainty().position_branches == read["position_branches"]
    document["position_branches"] = [{"errors_deg": ["0.1"]}]
    report.write_text(json.dumps(document))
    with pytest.raises(ValueError, match=r"position_branches .*'0\.1'"):
        read_baseline_report(report)
    document["position_branches"] = 5
    report.write_text(json.dumps(document))
    with pytest.raises(ValueError, match="position_branches must be a list, not 5"):
        read_baseline_report(report)
