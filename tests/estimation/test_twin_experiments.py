"""Twin experiments: simulated recordings with known parameters, identified from a wrong start.

The recordings are the paper's scenarios at 2500 PPR, 10 carrier revolutions, with 0.002 rad/s
of IAS noise and 10 ns of timing jitter (seeded): 2.8e-3 rad/s rms per interval. Every fit
starts healthy at the scenario's operating point, the condition unknown. "Within the reported
uncertainty" is asserted as within three standard deviations (the seeds are fixed; the
coverage of the 95 % intervals over many seeds is ``benchmarks/identify.py``'s business), and
an effect the verdict leaves out must have its true value, zero, inside the reported interval.
The eccentricity phase is compared modulo 120 degrees (identical planets).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetias.estimation import EstimationProblem, GaussNewtonSettings
from planetias.estimation.candidate import candidate_fit
from planetias.estimation.multiple_shooting import ShootingResiduals
from planetias.estimation.solve import fit_residuals
from planetias.model.dynamics import PARAMETER_NAMES

NUISANCE = ("input_speed", "load_torque", "mesh_damping_ratio", "encoder_offset")


def truth_values(truth):
    out = dict(zip(PARAMETER_NAMES, truth, strict=True))
    out["eccentricity_depth"] = math.hypot(out["eccentricity_a"], out["eccentricity_b"])
    out["eccentricity_phase_deg"] = math.degrees(
        math.atan2(out["eccentricity_b"], out["eccentricity_a"])
    )
    return out


def assert_within(estimate, truth, sigmas=3.0, modulo=None):
    error = estimate.value - truth
    if modulo is not None:
        error = (error + modulo / 2) % modulo - modulo / 2
    assert abs(error) <= sigmas * estimate.std, (estimate.name, estimate.value, truth, estimate.std)


def test_a_fault_fit_from_a_wrong_start_recovers_the_truth(identifier, twin):
    data, truth = twin("sun_fault", seed=11)
    ref = identifier.reference(data)
    ref["fault_tooth"] = 0.0
    problem = EstimationProblem(identifier.model, 2500, ("stiffness_loss", *NUISANCE), ref)
    start = dict(ref, stiffness_loss=0.1, load_torque=65.0, mesh_damping_ratio=0.08)
    average = data.periodic_average(identifier.lines)
    res = identifier._residuals(problem, average, 0.0028, None, 0.0)
    out = fit_residuals(res, problem.theta_of(start))
    assert out.converged, out.message
    fit = candidate_fit("localized fault", res, out, 0, (), 0.0)
    for name in ("stiffness_loss", *NUISANCE[:3]):
        true = dict(zip(PARAMETER_NAMES, truth, strict=True))[name]
        assert abs(fit.values[name] - true) <= 3 * fit.std[name], name
    assert fit.residual_rms == pytest.approx(0.0028, rel=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("condition", ["healthy", "sun_fault", "sun_eccentricity"])
def test_identification_of_each_condition(identifier, twin, condition):
    data, truth = twin(condition, seed=21)
    t = truth_values(truth)
    result = identifier.identify(data)
    expected = {
        "healthy": "healthy",
        "sun_fault": "localized fault",
        "sun_eccentricity": "eccentricity",
    }
    assert result.verdict == expected[condition]
    est = result.estimates
    loss, depth, phase, tooth = (
        est["tooth_stiffness_loss"],
        est["eccentricity_depth"],
        est["eccentricity_phase_deg"],
        est["fault_tooth"],
    )
    if t["stiffness_loss"] > 0:
        assert_within(loss, t["stiffness_loss"])
        assert tooth.value % 7 == 0 and tooth.identifiable
        assert abs(loss.value - t["stiffness_loss"]) < 0.02  # the target
    else:
        assert loss.value == 0.0 and loss.ci95[0] == 0.0 < loss.ci95[1] < 0.1
        assert tooth.value is None and not tooth.identifiable
        assert "not identifiable" in tooth.note
    if t["eccentricity_depth"] > 0:
        assert_within(depth, t["eccentricity_depth"])
        assert_within(phase, t["eccentricity_phase_deg"], modulo=120.0)
        assert "modulo 120 deg" in phase.note
    else:
        assert depth.value == 0.0 and depth.ci95[1] > 0.0
        assert phase.value is None and not phase.identifiable
        assert "zero eccentricity has no phase" in phase.note
    for name in ("input_speed", "load_torque", "mesh_damping_ratio"):
        assert_within(est[name], t[name])
    assert result.residual_rms == pytest.approx(result.quality.noise_rms, rel=0.05)
    evidence = {e.candidate: e for e in result.evidence}
    assert evidence[result.verdict].delta_bic == 0.0


@pytest.mark.slow
def test_multiple_shooting_fits_a_transient_the_periodic_mode_cannot(identifier, twin):
    """Two periods starting from the static deflection: a transient in the first tenth."""
    data, truth = twin("sun_fault", intervals=1250, seed=5, start="static", jitter=0.0)
    ref = identifier.reference(data)
    ref["fault_tooth"] = 0.0
    unknowns = ("stiffness_loss", "load_torque")
    problem = EstimationProblem(identifier.model, 2500, unknowns, ref)
    theta0 = problem.theta_of(dict(ref, stiffness_loss=0.2, load_torque=70.0))
    # multiple shooting from the periodic orbit's states at the nodes
    res = ShootingResiduals(
        problem, identifier.integrators, identifier.observation, data, 625, 625, 0.002
    )
    z0 = res.start_on_orbit(theta0, identifier.periodic)
    out = fit_residuals(res, z0, GaussNewtonSettings(max_iterations=15))
    assert out.converged, out.message
    assert np.max(np.abs(out.constraints)) < 1e-5
    shooting = candidate_fit("localized fault", res, out, 0, (), 0.0)
    true = dict(zip(PARAMETER_NAMES, truth, strict=True))
    for name in unknowns:
        assert abs(shooting.values[name] - true[name]) <= 3 * shooting.std[name], name
    assert shooting.residual_rms == pytest.approx(0.002, rel=0.1)
    # the periodic mode on the same record: the transient biases it by many of the shooting
    # fit's standard deviations, and its sandwich covariance (noise from the period scatter,
    # which holds the transient) owns up to it with a wider interval
    periodic_res = identifier._residuals(problem, data.periodic_average(625), 0.002, None, 0.0)
    periodic = fit_residuals(periodic_res, theta0)
    fit = candidate_fit("localized fault", periodic_res, periodic, 0, (), 0.0)
    bias = abs(fit.values["load_torque"] - true["load_torque"])
    assert bias > 3 * shooting.std["load_torque"]
    assert bias > 3 * abs(shooting.values["load_torque"] - true["load_torque"])
    assert fit.std["load_torque"] > 2 * shooting.std["load_torque"]
    assert fit.residual_rms > 2 * shooting.residual_rms


@pytest.mark.slow
def test_identify_in_multiple_shooting_mode(twin):
    """The whole pipeline with every candidate refined by multiple shooting (a transient)."""
    from planetias.estimation import IdentificationSettings, Identifier
    from planetias.scenarios.loader import load_scenario

    scenario = load_scenario("paper/healthy")
    settings = IdentificationSettings(mode="multiple_shooting", nuisance=("load_torque",))
    shooting = Identifier(scenario.parameters, scenario.simulation, 2500, settings)
    data, truth = twin("sun_fault", intervals=1250, seed=31, start="static", jitter=0.0)
    result = shooting.identify(data)
    assert result.mode == "multiple_shooting"
    assert result.verdict == "localized fault"
    true = dict(zip(PARAMETER_NAMES, truth, strict=True))
    assert_within(result.estimates["tooth_stiffness_loss"], true["stiffness_loss"])
    assert_within(result.estimates["load_torque"], true["load_torque"])
    assert result.fit_curves["measured"].size == data.size
    assert result.residual_rms == pytest.approx(0.002, rel=0.1)
    # the wrong models' fits may stall at the noise floor of the shooting residuals (a large
    # residual makes Gauss-Newton crawl); the verdict stands when no such fit comes near
    selected = result.selected
    assert selected.converged
    for fit in result.fits.values():
        assert fit.converged or fit.rss > 10 * selected.rss, (fit.candidate, fit.message)
