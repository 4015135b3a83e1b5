"""``planetias map`` and the reach of an offset sun's transmission error (issue 12)."""

from __future__ import annotations

import json

import pytest

from planetias.cli import main
from planetias.scenarios.discriminant_map import first_order_reach
from planetias.scenarios.loader import load_scenario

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
