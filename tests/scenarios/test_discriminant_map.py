"""``planetias map`` and the reach of an offset sun's transmission error (issue 12)."""

from __future__ import annotations

import json

import pytest

from planetias.cli import main
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.reports.discriminant_map import first_order_reach

# a short record, and fewer fault harmonics for a faster build (its lstsq is 3.5 s at 300)
SHORT = ["simulation.carrier_revolutions=2", "mesh_stiffness.fault_harmonics=150"]


@pytest.mark.slow
def test_map_judges_the_rule_and_a_position_error_lets_the_offset_reach_the_carrier(
    tmp_path, capsys
):
    out = tmp_path / "map"
    args = ["map", "paper/healthy", "--set", SHORT[0], "--set", SHORT[1], "--out", str(out)]
    args += ["--offsets", "0,20"]
    args += ["--faults", "0,0.3", "--balances", "classical", "--models", "transmission_error"]
    assert main([*args, "-q"]) == 0
    assert "rule right in" in capsys.readouterr().out
    result = json.loads((out / "map.json").read_text())
    assert (out / "map.md").is_file() and (out / "map_classical_transmission_error.png").is_file()
    cells = result["maps"]["classical"]["transmission_error"]
    # a fault alone is impulsive: the rule calls it, and calls the healthy set healthy
    assert cells["kurtosis_reconstructed"][0][1] > 4.5 > cells["kurtosis_reconstructed"][0][0]
    assert cells["rule_right"][0] == [True, True]
    # three equally spaced planets cancel the offset's transmission error in the carrier:
    # sum_i sin(x - 2 pi i / 3) = 0, so no sidebands at the mesh order ...
    symmetric = cells["ser"][1][0][0]
    assert symmetric < 1e-3
    # ... which a planet 0.03 deg off its place undoes
    scenario = load_scenario("paper/healthy", overrides=SHORT)
    (row,) = first_order_reach(scenario, (0.03,), 20.0, balances=("classical",))["classical"]
    assert row["ser"][0] > 10 * max(symmetric, 1e-4)


@pytest.mark.parametrize(
    ("option", "value", "expect"),
    [
        ("--offsets", "nan", "--offsets: nan must be a number in [0, 100000]"),
        ("--offsets", "inf", "--offsets: inf must be a number"),
        ("--offsets", "1e12", "--offsets: 1000000000000.0 must be a number"),
        ("--offsets", "-1", "--offsets: -1.0 must be a number"),
        ("--offsets", "", "--offsets: no values"),
        ("--offsets", "5,5", "a value given twice"),
        ("--faults", "1", "--faults: 1.0 must be a number in [0, 1)"),
        ("--faults", ".nan", "is not a comma-separated list"),
        ("--phase-deg", "nan", "--phase-deg nan must be a number in [-360, 360]"),
        ("--balances", "", "--balances: no values"),
        ("--models", "nope", "--models: 'nope' is not one of"),
    ],
)
def test_every_axis_is_checked_before_any_work(tmp_path, capsys, option, value, expect):
    import time

    start = time.process_time()
    code = main(["map", "paper/healthy", "--out", str(tmp_path / "m"), f"{option}={value}"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and expect in err, err
    assert time.process_time() - start < 2.0
    assert list(tmp_path.iterdir()) == []


def test_a_map_too_large_is_refused_before_any_work(tmp_path, capsys):
    many = ",".join(str(k) for k in range(1000))
    losses = ",".join(str(k / 1000) for k in range(1000))
    code = main(
        ["map", "paper/healthy", "--out", str(tmp_path), "--offsets", many, "--faults", losses]
    )
    err = capsys.readouterr().err
    assert code == 2 and "3000000 cells" in err and "more than the 2000" in err, err


@pytest.mark.slow
@pytest.mark.parametrize("fault", ["planet", "ring"])
def test_map_of_a_planet_or_ring_fault_reads_the_rule_at_that_gear_s_orders(
    tmp_path, capsys, fault
):
    """``--fault``: tooth 0 of planet 0 or of the ring; the rule read at 84/31 or 3, where a
    fault of 0.3 is impulsive and none is not (issue 22)."""
    out = tmp_path / "map"
    args = ["map", "paper/healthy", "--set", SHORT[0], "--set", SHORT[1], "--out", str(out)]
    args += ["--offsets", "0", "--faults", "0,0.3", "--balances", "classical"]
    assert main([*args, "--fault", fault, "-q"]) == 0
    assert f"classical, transmission_error, {fault} fault: rule right in 2/2" in (
        capsys.readouterr().out
    )
    result = json.loads((out / "map.json").read_text())
    assert result["fault"] == fault
    cells = result["maps"]["classical"]["transmission_error"]
    assert cells["kurtosis_reconstructed"][0][1] > 4.5 > cells["kurtosis_reconstructed"][0][0]
    assert cells["ser"][0][1][0] > 0.05 > cells["ser"][0][0][0]
