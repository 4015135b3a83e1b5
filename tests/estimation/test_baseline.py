"""The baseline (issue 21): a gearbox's own model from its healthy recordings.

The gearbox recorded differs from its scenario by 20-70 % in its torsional and mesh damping,
its planet pins and two masses (values nobody tuned to); its recordings are made as
``planetias record`` makes them (CVODES, another path than the fit's collocation), two loads,
10 revolutions each. Oracles: the values the recordings were simulated with.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetias.estimation import BaselineFitter, BaselineRecord, BaselineSettings
from planetias.estimation.baseline_selection import classify
from planetias.model.planet_positions import is_position_error, position_error
from planetias.model.structure import structural_value
from planetias.scenarios.loader import load_scenario

GEARBOX = [
    "damping.torsional_ratio=0.03",
    "damping.mesh_ratio=0.07",
    "model.planet_pin_stiffness_N_per_m=1.4e7",
    "gearset.masses_kg.sun=2.6",
    "gearset.masses_kg.carrier=6.0",
]
LOADS = (40.0, 75.0)


def true_value(parameters, name):
    if name == "mesh_damping_ratio":
        return parameters.damping.mesh
    if name == "mesh_stiffness_factor":
        return parameters.stiffness.factor
    if is_position_error(name):
        return position_error(parameters, name)
    return structural_value(name).get(parameters)


def test_classify_tells_a_told_value_from_an_exchangeable_pair_and_a_silent_one():
    rng = np.random.default_rng(3)
    told, pair = rng.normal(size=(400, 1)), rng.normal(size=(400, 1))
    silent = 1e-4 * rng.normal(size=(400, 1))
    speed = rng.normal(size=(400, 1))
    # the pair moves the residuals only through its sum: each on its own is free
    jac = np.hstack([50 * told, 30 * pair, 30 * pair, silent, speed + told])
    out = classify(jac, ["told", "a", "b", "silent"], 4, math.log(2), 0.1)
    assert out["classes"] == {"told": "tuned", "a": "combined", "b": "combined", "silent": "held"}
    assert out["partner"]["a"][0] == "b" and out["partner"]["a"][1] < -0.99
    assert out["information"]["rank"] == 3 and out["information"]["candidates"] == 4
    # the told value's deviation is what its column gives with the speed projected out
    nuisance = (speed + told)[:, 0] / np.linalg.norm(speed + told)
    column = 50 * told[:, 0]
    projected = column - nuisance * (nuisance @ column)
    assert out["std"]["told"] == pytest.approx(1.0 / np.linalg.norm(projected), rel=0.05)


@pytest.fixture(scope="module")
def tuned(recorded):
    records = []
    for load in LOADS:
        data, _, _ = recorded(
            "paper/healthy", [*GEARBOX, f"operating.load_torque_Nm={load}"], seed=int(load)
        )
        records.append(BaselineRecord(data, load))
    scenario = load_scenario("paper/healthy")
    # with the planets' positions (none is off): the mirror's likelihood-ratio refit holds them
    settings = BaselineSettings(positions=True)
    fitter = BaselineFitter(scenario.parameters, scenario.simulation, 2500, settings)
    return fitter, fitter.fit(records)


@pytest.mark.slow
def test_the_baseline_finds_the_gearbox_it_was_recorded_on(tuned):
    _, result = tuned
    truth = load_scenario("paper/healthy", GEARBOX).parameters
    assert result.converged, result.message
    for record in result.records:
        assert 0.8 < record.residual_over_noise < 1.2  # explained to the noise
    names = {v.name for v in result.tuned if v.kind == "tuned"}
    # what was changed is told: the mesh and torsional damping, the pins, the sun's and
    # the carrier's inertia (their masses)
    assert {"mesh_damping_ratio", "torsional_damping_ratio", "planet_pin_stiffness",
            "sun_inertia", "carrier_inertia"} <= names  # fmt: skip
    for v in result.tuned:
        if v.additive:  # a planet's position error: its deviation is in radians
            error = v.estimate - true_value(truth, v.name)
        else:
            error = math.log(v.estimate / true_value(truth, v.name))
        # a value reported told is told: never further from the truth than 4 of its
        # standard deviations (the pin and the carrier shaft, in series, are exchangeable
        # to -0.99: a selection that held one fixed would report the other told and wrong)
        assert abs(error) < 4 * v.relative_std, (v.name, v.estimate, v.relative_std)
    covered = sum(v.interval95[0] <= true_value(truth, v.name) <= v.interval95[1]
                  for v in result.tuned)  # fmt: skip
    assert covered >= len(result.tuned) - 2
    # the bearings are not in the paper's torsional balance: said so, not tuned
    absent = {u.name: u.reason for u in result.untold}
    assert "does not enter this model" in absent["sun_bearing_stiffness"]
    # no planet is off its position: the pair of small opposite errors the fit finds at the
    # mirror of their two orders is not required (a likelihood-ratio refit), so held at zero
    for name in ("planet_1_position_error", "planet_2_position_error"):
        assert "not required" in absent[name], absent.get(name)
    assert result.information["rank"] < result.information["candidates"]  # mass x pin damping


@pytest.mark.slow
def test_later_recordings_against_the_tuned_scenario(tuned, recorded):
    from planetias.estimation import IdentificationSettings, Identifier
    from planetias.estimation.baseline_fold import TunedUncertainty

    _, result = tuned
    scenario = load_scenario("paper/healthy")
    uncertainty = TunedUncertainty([v.name for v in result.tuned], result.covariance(), "test")
    against = Identifier(
        result.parameters, scenario.simulation, 2500, IdentificationSettings(), uncertainty
    )
    plain = Identifier(scenario.parameters, scenario.simulation, 2500, IdentificationSettings())
    fault, _, _ = recorded("paper/sun_fault", GEARBOX, seed=5)
    healthy, _, _ = recorded("paper/healthy", GEARBOX, seed=6)
    found = against.identify(fault)
    assert found.verdict == "localized fault", found.adequacy.message
    loss = found.estimates["tooth_stiffness_loss"]
    assert abs(loss.value - 0.3) < 0.02 and loss.ci95[0] <= 0.3 <= loss.ci95[1]
    assert found.baseline["report"] == "test"
    # the baseline's uncertainty widens the interval (it is folded in)
    bare = Identifier(result.parameters, scenario.simulation, 2500).identify(fault)
    assert loss.std > bare.estimates["tooth_stiffness_loss"].std
    assert against.identify(healthy).verdict == "healthy"
    # an eccentricity, whose carrier signature moves with the planets' positions
    eccentric, _, _ = recorded("paper/sun_eccentricity", GEARBOX, seed=8)
    assert against.identify(eccentric).verdict == "eccentricity"
    # without the baseline: not a wrong condition, and the advice names the culprits
    untuned = plain.identify(fault)
    assert untuned.verdict in ("inconclusive", "localized fault")
    if untuned.verdict == "inconclusive":
        named = {e["name"] for e in untuned.explanations}
        assert named & {"sun_inertia", "carrier_inertia", "planet_pin_stiffness",
                        "torsional_damping_ratio", "ring_support_stiffness",
                        "sun_shaft_stiffness"}  # fmt: skip
    assert plain.identify(healthy).verdict in ("inconclusive", "healthy")


def test_bad_baseline_input_is_refused_with_the_value():
    from planetias.estimation import MeasuredIAS

    data = MeasuredIAS(np.full(10, 19.0), np.arange(10), 2500)
    with pytest.raises(ValueError, match=r"load_torque=0\.0"):
        BaselineRecord(data, 0.0)
    with pytest.raises(TypeError, match="must be a MeasuredIAS"):
        BaselineRecord(np.ones(10), 40.0)
    with pytest.raises(ValueError, match="not one of"):
        BaselineSettings(candidates=("sun_inertia", "sun_inerta"))
    with pytest.raises(ValueError, match="identified_std=0"):
        BaselineSettings(identified_std=0)
    with pytest.raises(TypeError, match="sequence of names"):
        BaselineSettings(candidates="sun_inertia")
