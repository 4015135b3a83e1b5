"""The planets' position errors as a baseline's values (issue 21): their orders, their
coordinate and what the report and the tuned scenario say of them.

Oracles: orders worked out by hand (a common turn of every planet is the encoder's offset),
and the model's own position direction against rebuilt models (tests/model/
test_planet_positions.py); the end-to-end recovery is in tests/estimation/test_baseline.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetias.estimation.baseline_fold import TunedUncertainty
from planetias.estimation.baseline_inputs import BaselineSettings
from planetias.estimation.baseline_positions import (
    describe_std,
    relabellings,
)
from planetias.estimation.baseline_result import TunedValue
from planetias.estimation.baseline_selection import PRIOR_STD, classify
from planetias.scenarios.loader import load_scenario as load_scenario_plain


def test_the_orders_of_three_planets_by_hand():
    # (0, 1, -2): planet 1 and 2 exchanged is (0, -2, 1); planet 0 and 1 exchanged is
    # (1, 0, -2) turned back by 1, (0, -1, -3); and so on: five other orders
    got = {tuple(round(v, 12) for v in b) for b in relabellings((0.0, 1.0, -2.0), (1, 2))}
    assert got == {(0.0, -2.0, 1.0), (0.0, -1.0, -3.0), (0.0, -3.0, -1.0), (0.0, 2.0, 3.0),
                   (0.0, 3.0, 2.0)}  # fmt: skip
    # two planets: the other order is the mirror; equal errors have no other order
    assert relabellings((0.0, 0.5), (1,)) == [(0.0, -0.5)]
    assert relabellings((0.0, 0.0, 0.0), (1, 2)) == []
    # five planets: the turns and swaps only (4 + 10 orders less the ones that coincide)
    errors = (0.0, 0.1, 0.2, 0.4, 0.8)
    five = relabellings(errors, (1, 2, 3, 4))
    assert len(five) == 14  # the turns' 4 and the swaps' 10, none alike for these errors

    def differences(e):  # what a relabelling and a common turn keep: the set's spacings
        return sorted(round(a - b, 12) for a in e for b in e)

    for branch in five:
        assert branch[0] == 0.0 and branch != errors
        assert differences(branch) == differences(errors)


def test_the_coordinate_has_the_log_ratios_prior():
    # a tenth of the coordinate: 0.1 x 0.1 deg / ln 2 of position, by hand
    assert describe_std(0.1, PRIOR_STD) == "+-0.0144 deg"
    # the classification's reasons read the position in degrees, the others in per cent
    rng = np.random.default_rng(5)
    jac = np.hstack([40 * rng.normal(size=(300, 1)), 1e-5 * rng.normal(size=(300, 1))])
    shown = {"planet_1_position_error": lambda s: describe_std(s, PRIOR_STD)}
    out = classify(jac, ["sun_inertia", "planet_1_position_error"], 2, PRIOR_STD, 0.1, shown)
    assert out["classes"] == {"sun_inertia": "tuned", "planet_1_position_error": "held"}
    assert "deg against the prior's" in out["reasons"]["planet_1_position_error"]
    assert "%" not in out["reasons"]["planet_1_position_error"]


def test_an_explanation_says_a_position_s_change_in_degrees():
    from planetias.estimation.baseline_fold import change_text

    assert change_text({"change_rad": math.radians(0.012), "log_change": None}) == "+0.012 deg"
    assert change_text({"change_rad": None, "log_change": math.log(1.1)}) == "+10 %"


def test_an_additive_value_reports_its_change_in_its_unit():
    v = TunedValue("planet_1_position_error", "rad", 0.0, 2e-4, 3e-5, (1.4e-4, 2.6e-4),
                   additive=True)  # fmt: skip
    assert v.change == pytest.approx(2e-4)  # not a ratio to a scenario value of zero
    assert v.to_dict()["additive"] is True


def test_the_positions_are_fitted_only_when_asked_for():
    from planetias.estimation import BaselineFitter

    scenario = load_scenario_plain("paper/healthy")
    plain = BaselineFitter(scenario.parameters, scenario.simulation, 2500)
    assert not any("position" in n for n in plain.candidates)
    asked = BaselineFitter(
        scenario.parameters, scenario.simulation, 2500, BaselineSettings(positions=True)
    )
    assert asked.candidates[-2:] == ("planet_1_position_error", "planet_2_position_error")


def test_a_positions_fit_far_from_the_noise_is_refitted_in_the_jacobian_s_units(monkeypatch):
    """Where the positions are fitted the trust region is in the values' prior units
    first; a fit that stops unconverged there (the paper's gearbox B did, at 11 and 21 times
    the noise) is done again in the Jacobian's units, the better kept, and both counted."""
    from planetias.estimation import BaselineFitter
    from planetias.estimation import baseline as module
    from planetias.estimation.fit import FitOutcome

    scenario = load_scenario_plain("paper/healthy")
    fitter = BaselineFitter(
        scenario.parameters, scenario.simulation, 2500, BaselineSettings(positions=True)
    )
    scales = []

    def outcome(converged, cost, iterations):
        return FitOutcome(np.zeros(3), np.zeros(2), None, cost, converged, "", iterations, 1, 0.0)

    def fake(res, theta0, settings, callback, x_scale, expected=None):
        scales.append(x_scale)
        return outcome(False, 9e4, 60) if x_scale == 1.0 else outcome(True, 700.0, 40)

    monkeypatch.setattr(module, "solve", fake)
    records = [object(), object()]
    kept = fitter._solve(("planet_1_position_error",), np.zeros(5), records, None, "fit 1")
    assert scales == [1.0, "jac"] and kept.converged and kept.iterations == 100
    scales.clear()  # an adequate fit in prior units is kept as it is
    near = 0.55 * (2 * fitter.lines + 1)  # half a chi-square 1.1 times the expected
    fake_ok = lambda *a, **k: scales.append(a[4]) or outcome(True, near, 30)  # noqa: E731
    monkeypatch.setattr(module, "solve", fake_ok)
    assert fitter._solve(("planet_1_position_error",), np.zeros(5), records, None, "s").cost
    assert scales == [1.0]
    scales.clear()  # without positions: the Jacobian's units alone
    fitter._solve(("sun_inertia",), np.zeros(5), records, None, "s")
    assert scales == ["jac"]


def test_names_and_branches_are_checked():
    assert BaselineSettings(candidates=("planet_2_position_error",)).candidates == (
        "planet_2_position_error",
    )
    with pytest.raises(ValueError, match="planet_position_eror"):
        BaselineSettings(candidates=("planet_position_eror",))
    with pytest.raises(ValueError, match=r"position branch \[0\.0, 0\.7\]"):
        TunedUncertainty((), np.zeros((0, 0)), position_branches=((0.0, 0.7),))
    from planetias.estimation import Identifier

    scenario = load_scenario_plain("paper/healthy")
    two = TunedUncertainty((), np.zeros((0, 0)), "t.json", position_branches=((0.0, 1e-4),))
    with pytest.raises(ValueError, match=r"t\.json: a position branch of 2 planets for a set of 3"):
        Identifier(scenario.parameters, scenario.simulation, 2500, baseline=two)
    far = TunedUncertainty(("planet_5_position_error",), np.eye(1) * 1e-10, "t.json")
    with pytest.raises(ValueError, match=r"t\.json: 'planet_5_position_error' is not a planet"):
        Identifier(scenario.parameters, scenario.simulation, 2500, baseline=far)


# gearbox P of benchmarks/baseline.py: damping, pin and masses off the realistic scenario,
# and its planets 0.045-0.06 deg from where the scenario puts them ([0, 0.03, -0.02] deg)
GEARBOX_P = [
    "damping.torsional_ratio=0.03",
    "damping.mesh_ratio=0.07",
    "model.planet_pin_stiffness_N_per_m=5e8",
    "gearset.masses_kg.sun=2.6",
    "gearset.masses_kg.carrier=6.0",
    "gearset.planet_position_error_deg=[0, -0.015, 0.04]",
    "encoder.line_error_urad_rms=0",
]


@pytest.mark.slow
def test_a_realistic_gearbox_s_unknown_planet_positions_and_a_later_offset(recorded):
    from planetias.estimation import BaselineFitter, BaselineRecord, Identifier

    records = []
    for load in (40.0, 75.0):
        overrides = [*GEARBOX_P, f"operating.load_torque_Nm={load}"]
        data, _, _ = recorded("realistic/healthy", overrides, seed=int(load))
        records.append(BaselineRecord(data, load))
    scenario = load_scenario_plain("realistic/healthy")
    settings = BaselineSettings(positions=True)
    result = BaselineFitter(scenario.parameters, scenario.simulation, 2500, settings).fit(records)
    assert result.converged, result.message
    for record in result.records:
        assert 0.9 < record.residual_over_noise < 1.1  # without the positions: 1.13 and 1.33
    # the errors as a set: the truth within 4 of their deviations in the fitted order or in
    # one the recordings could not exclude
    truth = np.radians([0.0, -0.015, 0.04])
    fitted = {v.name: v for v in result.tuned if v.additive}
    assert set(fitted) == {"planet_1_position_error", "planet_2_position_error"}
    orders = [np.array(result.parameters.gearset.planet_position_errors)]
    orders += [np.radians(b["errors_deg"]) for b in result.position_branches]
    std = np.array([0.0, *(fitted[f"planet_{i}_position_error"].relative_std for i in (1, 2))])
    assert any(np.all(np.abs(o - truth)[1:] < 4 * std[1:]) for o in orders), orders
    # a later 20 um offset at 30 deg: the order the recording tells apart is found
    later, _, _ = recorded("realistic/sun_eccentricity", GEARBOX_P, seed=7)
    found = Identifier(
        result.parameters, scenario.simulation, 2500, baseline=result.uncertainty("test")
    ).identify(later)
    assert found.verdict == "eccentricity", found.adequacy.message
    assert abs(found.estimates["eccentricity_phase_deg"].value - 30.0) < 5.0
    # (its size moves with what the baseline left combined, the sun bearing above all:
    # 21.0 and 31.9 um in two runs of the benchmark; docs/validation.md 11.3)


def test_an_order_whose_identification_fails_is_said_and_the_result_kept():
    import dataclasses
    from types import SimpleNamespace

    from planetias.estimation.position_labels import identify_over_labellings
    from planetias.estimation.result import ConvergenceError

    @dataclasses.dataclass(frozen=True)
    class Result:  # the fields the relabelling reads and replaces
        verdict: str
        adequacy: object
        notes: dict
        seconds: float

    params = load_scenario_plain("paper/healthy").parameters
    branches = ((0.0, 2e-4, -1e-4), (0.0, -1e-4, 2e-4))

    class Stand:  # an identifier: each other order's fit fails
        def __init__(self, parameters, simulation, ppr, settings, baseline):
            self.model = SimpleNamespace(params=parameters)
            self.simulation, self.ppr, self.settings, self.baseline = (
                simulation, ppr, settings, baseline)  # fmt: skip

        def identify(self, data, progress=None):
            raise ConvergenceError("the both fit did not converge", fit=None)

    baseline = TunedUncertainty((), np.zeros((0, 0)), "t.json", position_branches=branches)
    stand = Stand(params, None, 2500, None, baseline)
    left = Result("inconclusive", SimpleNamespace(residual_over_noise=1.8), {}, 1.0)
    out = identify_over_labellings(stand, None, left)
    assert out.verdict == "inconclusive" and out.seconds == 1.0
    note = out.notes["position_labels"]
    assert note.count("not identified (the both fit did not converge)") == 2
    # a result that explains its recording is never identified again
    right = Result("healthy", SimpleNamespace(residual_over_noise=1.0), {}, 1.0)
    assert identify_over_labellings(stand, None, right) is right
