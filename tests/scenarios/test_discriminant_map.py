"""``planetias map`` and the reach of an offset sun's transmission error (issue 12)."""

from __future__ import annotations

import json

import pytest

from planetias.scenarios.cli import main
from planetias.scenarios.discriminant_map import first_order_reach
from planetias.scenarios.loader import load_scenario


@pytest.mark.slow
def test_map_writes_its_files_and_judges_the_rule(tmp_path, capsys):
    out = tmp_path / "map"
    args = ["map", "paper/healthy", "--out", str(out), "--offsets", "0,20", "--faults", "0,0.3"]
    assert main([*args, "--balances", "classical", "--models", "transmission_error", "-q"]) == 0
    assert "rule right in" in capsys.readouterr().out
    result = json.loads((out / "map.json").read_text())
    assert (out / "map.md").is_file() and (out / "map_classical_transmission_error.png").is_file()
    cells = result["maps"]["classical"]["transmission_error"]
    # a fault alone is impulsive: the rule calls it, and calls the healthy set healthy
    assert cells["kurtosis_reconstructed"][0][1] > 4.5 > cells["kurtosis_reconstructed"][0][0]
    assert cells["rule_right"][0] == [True, True]
    # three equally spaced planets cancel the offset's transmission error in the carrier:
    # sum_i sin(x - 2 pi i / 3) = 0, so no sidebands at the mesh order
    assert cells["ser"][1][0][0] < 1e-3


@pytest.mark.slow
def test_a_planet_position_error_lets_the_transmission_error_reach_the_carrier():
    scenario = load_scenario("paper/healthy")
    reach = first_order_reach(scenario, (0.0, 0.03), 20.0, balances=("classical",))
    symmetric, asymmetric = reach["classical"]
    assert symmetric["ser"][0] < 1e-3
    assert asymmetric["ser"][0] > 10 * max(symmetric["ser"][0], 1e-4)
