"""Jacobians against finite differences, one direction at a time (casadi issue #4383).

The periodic mode's Jacobian is itself by forward differences (each column over one period
from the orbit moved by the previous Jacobian's sensitivity) with the load and encoder-offset
columns analytic; it is checked against central differences of independently converged
orbits. Multiple shooting's node-state derivatives come from the variational equations
integrated with the state; they are checked against differences of the state integrator,
direction by direction, and so are casadi's own forward sensitivities (not used: slower).

Tolerances (measured in brackets): finite-difference columns 8 % (0.1-6 %: the
integrator's step pattern moves with the parameters), analytic columns 1 % (0.06-0.5 %),
variational fundamental matrix 1e-4 of its largest entry (5e-6: the state integrator and the
variational one take different steps), casadi's sensitivities with 3 and 12
directions 1e-3 relative to the variational ones (4e-5).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetias.estimation import (
    EstimationProblem,
    IdentificationSettings,
    Identifier,
    MeasuredIAS,
    multiple_shooting,
)
from planetias.estimation.multiple_shooting import ShootingResiduals
from planetias.estimation.periodic_fit import PeriodicResiduals
from planetias.model.dynamics import PARAMETER_NAMES
from planetias.scenarios.loader import load_scenario

UNKNOWNS = (
    "stiffness_loss",
    "eccentricity_a",
    "eccentricity_b",
    "input_speed",
    "load_torque",
    "mesh_damping_ratio",
    "encoder_offset",
    "ias_offset",
)
ANALYTIC = {"load_torque", "encoder_offset", "ias_offset"}


def reference_values(identifier, **values):
    ref = dict(zip(PARAMETER_NAMES, identifier.model.nominal_parameters, strict=True))
    ref.update(encoder_offset=0.0, ias_offset=0.0)
    ref.update(values)
    return ref


@pytest.fixture(scope="module")
def periodic_problem(identifier, twin):
    data, _ = twin("sun_fault_eccentricity", intervals=2500, seed=4)
    ref = reference_values(
        identifier,
        stiffness_loss=0.3,
        eccentricity_a=0.5 * math.cos(0.3),
        eccentricity_b=0.5 * math.sin(0.3),
    )
    problem = EstimationProblem(identifier.model, 2500, UNKNOWNS, ref)
    average = data.periodic_average(identifier.lines)
    return problem, PeriodicResiduals(problem, identifier.periodic, average, 0.0028)


def central_columns(identifier, problem, weights, theta):
    """Central differences, each prediction over three periods from the base orbit."""
    p0, offset0, _ = problem.model_parameters(theta)
    start = identifier.periodic.predict(p0, offset0)[1].start
    ps, offsets, extra, steps = [], [], [], []
    for i, name in enumerate(problem.names):
        h = 10.0 * problem.steps()[i] if name not in ANALYTIC else 0.02
        steps.append(h)
        for sign in (1.0, -1.0):
            shifted = theta.copy()
            shifted[i] += sign * h
            p, offset, ias_offset = problem.model_parameters(shifted)
            ps.append(p)
            offsets.append(offset)
            extra.append(ias_offset)
    ias, _ = identifier.periodic.predict_from(ps, offsets, [start] * len(ps), 3)
    columns = []
    for i, h in enumerate(steps):
        up = weights * (ias[2 * i] + extra[2 * i])
        down = weights * (ias[2 * i + 1] + extra[2 * i + 1])
        columns.append((up - down) / (2.0 * h))
    return np.column_stack(columns)


def test_periodic_jacobian_against_central_differences(identifier, periodic_problem):
    problem, res = periodic_problem
    theta = problem.theta_of(problem.reference)
    reference = central_columns(identifier, problem, res.weights, theta)
    first = res.jacobian(theta)  # two periods per column: no sensitivity known yet
    second = res.jacobian(theta + 1e-3)  # one period per column from the sensitivity
    for jac in (first, second):
        for i, name in enumerate(problem.names):
            ref = reference[:, i]
            error = np.linalg.norm(jac[:, i] - ref) / np.linalg.norm(ref)
            assert error < (0.01 if name in ANALYTIC else 0.08), (name, error)


def test_variational_fundamental_matrix_one_direction_at_a_time(identifier):
    ints = identifier.integrators
    p = identifier.model.nominal_parameters.copy()
    p[0] = 0.3
    x0 = identifier.model.static_initial_state(p)
    x, phi = ints.run_variational(50, x0, p, 0.1)
    base = ints.run(50, x0, p, 0.1)
    np.testing.assert_allclose(x, base, rtol=1e-5, atol=1e-5)
    for i in range(x0.size):
        h = 1.0  # the equations are affine in the state: any step is exact but for noise
        step = np.zeros_like(x0)
        step[i] = h
        diff = (ints.run(50, x0 + step, p, 0.1) - ints.run(50, x0 - step, p, 0.1)) / (2 * h)
        column = phi[:, :, i].T
        scale = max(float(np.max(np.abs(diff))), 1e-12)
        assert float(np.max(np.abs(column - diff))) < 1e-4 * max(scale, 1.0), i


@pytest.mark.parametrize("directions", [3, 12])
def test_casadi_forward_sensitivities_agree_with_the_variational_equations(identifier, directions):
    """Casadi issue #4383 reports wrong sensitivities for three or more directions."""
    ints = identifier.integrators
    p = identifier.model.nominal_parameters.copy()
    x0 = identifier.model.static_initial_state(p)
    _, phi = ints.run_variational(50, x0, p, 0.1)
    integrator = ints.simulator.integrator(
        "sensitivity_test", False, ints.grid(50), jit=False, shifted=True
    )
    pp = np.append(p, 0.1)
    xf = integrator(x0=x0, p=pp)["xf"]
    forward = integrator.forward(directions)
    seeds = {name: 0 for name in forward.name_in()}
    seeds.update(x0=x0, p=pp, out_xf=xf)
    seeds["fwd_x0"] = np.eye(x0.size)[:, :directions]
    seeds["fwd_p"] = np.zeros((pp.size, directions))
    out = forward(**seeds)["fwd_xf"].full()
    width = 51
    for d in range(directions):
        block = out[:, d * width : (d + 1) * width]
        expected = phi[:, :, d].T
        error = float(np.max(np.abs(block - expected)))
        assert error < 1e-3 * max(float(np.max(np.abs(expected))), 1.0), (d, error)


def test_multiple_shooting_jacobians_against_finite_differences(identifier, twin, monkeypatch):
    """Node columns against differences through the affine operators (exact in the state);
    parameter columns against central differences of the residuals as the solver sees them
    (each interval integrated from its node); the two evaluations agree."""
    data, _ = twin("sun_fault", intervals=2500, seed=4)
    short = MeasuredIAS(data.speed[:120], data.end_line[:120], data.ppr, "short")
    ref = reference_values(identifier, stiffness_loss=0.3)
    unknowns = ("stiffness_loss", "load_torque", "encoder_offset")
    problem = EstimationProblem(identifier.model, 2500, unknowns, ref)
    res = ShootingResiduals(
        problem, identifier.integrators, identifier.observation, short, 60, None, 0.0028
    )
    theta = problem.theta_of(ref)
    z = res.start_on_orbit(theta, identifier.periodic)
    z[problem.size :] += 0.01  # off the orbit: gaps and transients
    jac = res.jacobian(z).toarray()
    cjac = res.constraint_jacobian(z).toarray()
    monkeypatch.setattr(multiple_shooting, "_DIRECT_INTERVALS", 0)
    affine = ShootingResiduals(
        problem, identifier.integrators, identifier.observation, short, 60, None, 0.0028
    )
    gap = res.residuals(z) - affine.residuals(z)
    # in residual units (the noise's rms is 1): the integrator's own noise, measured 5.1e-4
    # (1.4e-6 rad/s)
    assert np.sqrt(np.mean(gap**2)) < 2e-3
    k = problem.size
    n = identifier.model.n_states
    for i in [*range(k), k, k + 5, k + n + 11, k + 2 * n + 3]:
        h = 10.0 * problem.steps()[i] if i < k else 1e-3
        up, down = z.copy(), z.copy()
        up[i] += h
        down[i] -= h
        numeric = res if i < k else affine
        r_diff = (numeric.residuals(up) - numeric.residuals(down)) / (2 * h)
        c_diff = (numeric.constraints(up) - numeric.constraints(down)) / (2 * h)
        tolerance = 0.08 if i < k else 1e-4
        for analytic, numeric in ((jac[:, i], r_diff), (cjac[:, i], c_diff)):
            norm = np.linalg.norm(numeric)
            if norm > 1e-9:
                assert np.linalg.norm(analytic - numeric) / norm < tolerance, i


@pytest.fixture(scope="module")
def asymmetric_identifier():
    """The paper's set with planet 2 0.03 deg off: three equally spaced, in-phase planets
    cancel the offset's transmission error in the carrier to first order (issue 12)."""
    scenario = load_scenario(
        "paper/healthy", overrides=["gearset.planet_position_error_deg=[0, 0.03, 0]"]
    )
    return Identifier(scenario.parameters, scenario.simulation, 2500, IdentificationSettings())


def test_sun_offset_sensitivities_against_central_differences(asymmetric_identifier, twin):
    """The transmission error's offset [um], about 5 um at 40 deg, on an asymmetric carrier
    (the residuals' Jacobian does not depend on the data: the paper's twin serves)."""
    identifier = asymmetric_identifier
    data, _ = twin("healthy", intervals=2500, seed=4)
    offsets = ("eccentricity_offset_a", "eccentricity_offset_b")
    ref = reference_values(
        identifier,
        eccentricity_offset_a=5.0 * math.cos(0.7),
        eccentricity_offset_b=5.0 * math.sin(0.7),
    )
    problem = EstimationProblem(identifier.model, 2500, offsets, ref)
    average = data.periodic_average(identifier.lines)
    res = PeriodicResiduals(problem, identifier.periodic, average, 0.0028)
    theta = problem.theta_of(problem.reference)
    reference = central_columns(identifier, problem, res.weights, theta)
    jac = res.jacobian(theta)
    for i, name in enumerate(offsets):
        ref_column = reference[:, i]
        assert np.linalg.norm(ref_column) > 1.0, name  # visible: well above the noise
        error = np.linalg.norm(jac[:, i] - ref_column) / np.linalg.norm(ref_column)
        assert error < 0.08, (name, error)
