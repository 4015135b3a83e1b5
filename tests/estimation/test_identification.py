"""Identification of recordings with known parameters, from a wrong start.

The recordings are the paper's scenarios recorded as ``planetias record`` records them
(another integrator than the fit's: CVODES at the scenario's tolerances, Hermite crossings)
at 2500 PPR, 10 carrier revolutions, with 0.002 rad/s of IAS noise and 10 ns of timing jitter
(seeded): 2.8e-3 rad/s rms per interval. Every fit starts healthy at the scenario's operating
point, the condition unknown. "Within the reported uncertainty" is asserted as within three
standard deviations (the seeds are fixed; the coverage of the 95 % intervals over many seeds
is ``benchmarks/identify.py``'s business), and an effect the verdict leaves out must have its
true value, zero, inside the reported interval. The eccentricity phase is compared modulo 120
degrees (identical planets).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetias.estimation import (
    EstimationProblem,
    IdentificationSettings,
    Identifier,
    PeriodicResiduals,
    solve,
)
from planetias.estimation.candidates import candidate_fit
from planetias.estimation.shooting import RecordResiduals
from planetias.model.dynamics import PARAMETER_NAMES
from planetias.scenarios.loader import load_scenario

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


def test_a_fault_fit_from_a_wrong_start_recovers_the_truth(identifier, recorded):
    data, truth, _ = recorded("paper/sun_fault", seed=11)
    ref = dict(identifier.reference(data), fault_tooth=0.0)
    problem = EstimationProblem(identifier.model, 2500, ("stiffness_loss", *NUISANCE), ref)
    start = dict(ref, stiffness_loss=0.1, load_torque=65.0, mesh_damping_ratio=0.08)
    average = data.periodic_average(identifier.lines)
    res = PeriodicResiduals(problem, identifier.prediction, average, 0.0028, identifier.floor)
    out = solve(res, problem.theta_of(start))
    assert out.converged, out.message
    fit = candidate_fit("localized fault", res, out, 0, (), 0.0)
    true = dict(zip(PARAMETER_NAMES, truth, strict=True))
    for name in ("stiffness_loss", *NUISANCE[:3]):
        assert abs(fit.values[name] - true[name]) <= 3 * fit.std[name], name
    assert fit.residual_rms == pytest.approx(0.0028, rel=0.05)


@pytest.mark.slow
@pytest.mark.parametrize(
    "condition", ["healthy", "sun_fault", "sun_eccentricity", "sun_fault_eccentricity"]
)
def test_identification_of_each_condition(identifier, recorded, condition):
    data, truth, _ = recorded(f"paper/{condition}", seed=21)
    t = truth_values(truth)
    result = identifier.identify(data)
    expected = {
        "healthy": "healthy",
        "sun_fault": "localized fault",
        "sun_eccentricity": "eccentricity",
        "sun_fault_eccentricity": "both",
    }
    assert result.verdict == expected[condition]
    assert result.selected.converged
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
    for fit in result.fits.values():  # a standard solver's stopping rules: all converge
        assert fit.converged, (fit.candidate, fit.message)
    # a recording some candidate explains does not pay for the severe starts (an
    # eccentricity's fault fit alone is inadequate: they once ran on every one)
    assert not any(key.startswith("severe") for key in result.notes), result.notes
    # nor for the ring's fits: a ring tooth's best linearised gain is far below its two
    # unknowns' penalty (2 ln n = 20) beside each of these conditions' own base; beside the
    # healthy fit the eccentricity's lines gave it 542 on this eccentricity record, and the
    # ring's fits ran (docs/performance.md section 3)
    assert result.notes["ring_candidates"].startswith("not fitted"), result.notes


@pytest.mark.slow
def test_the_record_fit_follows_a_transient_the_periodic_mode_cannot(identifier, recorded):
    """Two periods starting from the static deflection: a transient in the first tenth."""
    data, truth, _ = recorded(
        "paper/sun_fault",
        ["simulation.steady_state=transient"],
        revolutions=0.5,
        seed=5,
        jitter=0.0,
    )
    ref = dict(identifier.reference(data), fault_tooth=0.0)
    unknowns = ("stiffness_loss", "load_torque")
    problem = EstimationProblem(identifier.model, 2500, unknowns, ref)
    start = dict(ref, stiffness_loss=0.2, load_torque=70.0)
    res = RecordResiduals(problem, identifier.prediction, data, 0.002, identifier.floor)
    out = solve(res, res.start(start))
    assert out.converged, out.message
    shooting = candidate_fit("localized fault", res, out, 0, (), 0.0)
    true = dict(zip(PARAMETER_NAMES, truth, strict=True))
    for name in unknowns:
        assert abs(shooting.values[name] - true[name]) <= 3 * shooting.std[name], name
    assert shooting.residual_rms == pytest.approx(0.002, rel=0.1)
    # the periodic mode on the same record: the transient biases it by many of the record
    # fit's standard deviations, and its residual is far above the noise
    periodic_res = PeriodicResiduals(
        problem, identifier.prediction, data.periodic_average(625), 0.002, identifier.floor
    )
    periodic = solve(periodic_res, problem.theta_of(start))
    fit = candidate_fit("localized fault", periodic_res, periodic, 0, (), 0.0)
    bias = abs(fit.values["load_torque"] - true["load_torque"])
    assert bias > 3 * shooting.std["load_torque"]
    assert bias > 3 * abs(shooting.values["load_torque"] - true["load_torque"])
    assert fit.residual_rms > 2 * shooting.residual_rms


@pytest.mark.slow
def test_multiple_shooting_identifies_the_recording_it_once_stalled_on(recorded):
    """The record that made the old multiple-shooting fit stall and exit 1 ("no step lowers
    the cost; the Gauss-Newton step predicted 1.88"): paper/sun_fault, 10 revolutions,
    2 mrad/s and 10 ns, seed 1001."""
    data, truth, _ = recorded("paper/sun_fault", seed=1001)
    scenario = load_scenario("paper/healthy")
    settings = IdentificationSettings(mode="multiple_shooting")
    shooting = Identifier(scenario.parameters, scenario.simulation, 2500, settings)
    result = shooting.identify(data)
    assert result.mode == "multiple_shooting"
    assert result.verdict == "localized fault"
    true = dict(zip(PARAMETER_NAMES, truth, strict=True))
    assert_within(result.estimates["tooth_stiffness_loss"], true["stiffness_loss"])
    assert_within(result.estimates["load_torque"], true["load_torque"])
    assert result.fit_curves["measured"].size == data.size
    assert result.residual_rms == pytest.approx(result.quality.noise_rms, rel=0.05)
    for fit in result.fits.values():
        assert fit.converged, (fit.candidate, fit.message)
        assert np.isfinite(fit.chi_square)
