"""The paper's conditions under the translational-torsional model, through the CLI."""

import json

import pytest

from planetias.cli import main

TRANSLATIONAL = [
    "--set",
    "model.dofs=translational_torsional",
    "--set",
    "model.planet_pin_stiffness_N_per_m=1e8",  # the planet bearings (1e7 is the paper's soft pin)
    "--set",
    "simulation.carrier_revolutions=0.25",
]


@pytest.mark.slow
# fault beside eccentricity (the other conditions are its parts; all four are run in
# docs/validation.md, and the tutorial's compare command runs sun_fault); about 5 s
@pytest.mark.parametrize("condition", ["sun_fault_eccentricity"])
def test_run_paper_conditions_under_the_translational_model(condition, tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["run", f"paper/{condition}", "--out", str(out), "--json", *TRANSLATIONAL])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    summary = json.loads(captured.out)
    assert summary["torque_balance"] == "translational_torsional"
    assert summary["floquet_max_abs"] < 1e-2
    assert abs(summary["carrier_speed_relative_error"]) < 1e-9
    speeds = summary["mean_speeds_rad_per_s"]
    assert len(speeds) == 18
    assert abs(speeds["carrier_x"]) < 1e-9 and abs(speeds["planet1_radial"]) < 1e-9


def test_modes_under_the_translational_model(capsys):
    code = main(["modes", "paper/healthy", "--json", *TRANSLATIONAL])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    report = json.loads(captured.out)
    assert report["floquet_method"] == "magnus" and report["stable"]
    assert len(report["natural_frequencies_hz"]) == 18
    assert report["dofs"][:9] == [
        "sun_x",
        "sun_y",
        "sun",
        "ring_x",
        "ring_y",
        "ring",
        "carrier_x",
        "carrier_y",
        "carrier",
    ]


@pytest.mark.parametrize(
    "override, fragment",
    [
        ("model.dofs=lin_parker", "model.dofs"),
        ("model.bearings.sun_N_per_m=-1", "model.bearings.sun_N_per_m"),
        ("model.bearings.ring_damping_ratio=3", "model.bearings.ring_damping_ratio"),
    ],
)
def test_bad_translational_keys_are_one_line_exit_2(override, fragment, capsys):
    code = main(["modes", "paper/healthy", "--set", override])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("planetias: error:") and fragment in err
