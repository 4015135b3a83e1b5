"""The solver, covariance, identifiability and model selection on problems with known answers.

No gear model here: exponential and linear least squares whose optimum and covariance are known
in closed form (tolerances 1e-6 relative unless said). The solver is scipy's trust-region
least squares behind :func:`planetias.estimation.solve`; these tests hold its use (bounds, the
statistical stop, the outcome it reports), not scipy itself.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from planetias.estimation import CandidateFit, SolverSettings, solve
from planetias.estimation.selection import bic_strength, compare
from planetias.estimation.uncertainty import (
    Z95,
    correlation,
    covariance,
    depth_and_phase,
    depth_detection_limit,
    interval,
    linear_detection_limit,
)

T = np.linspace(0.0, 2.0, 50)
EXACT = SolverSettings(chi_square_tolerance=1e-14, xtol=1e-14, gtol=1e-14)


def exponential(noise_seed=None, scale=1.0, lower=(-np.inf, -np.inf), upper=(np.inf, np.inf)):
    """A residuals object of ``z0 exp(-z1 t)`` against ``2 exp(-1.3 t)`` (noisy on request)."""
    y = 2.0 * np.exp(-1.3 * T)
    if noise_seed is not None:
        y = y + 0.01 * np.random.default_rng(noise_seed).standard_normal(T.size)

    def residuals(z):
        return (z[0] * np.exp(-z[1] * T) - y) / scale

    def jacobian(z):
        e = np.exp(-z[1] * T)
        return np.column_stack([e, -z[0] * T * e]) / scale

    problem = SimpleNamespace(bounds=lambda: (np.array(lower), np.array(upper)))
    return SimpleNamespace(residuals=residuals, jacobian=jacobian, problem=problem)


def test_an_exact_fit_from_far():
    out = solve(exponential(), np.array([0.5, 4.0]), EXACT)
    assert out.converged, out.message
    np.testing.assert_allclose(out.theta, [2.0, 1.3], rtol=1e-6)
    assert out.iterations < 20 and out.evaluations >= out.iterations


def test_statistical_stop_leaves_less_than_the_tolerance_to_gain():
    """Residuals in noise units: stop when an iteration gains < 0.01 chi-square."""
    res = exponential(noise_seed=3, scale=0.01)
    out = solve(res, np.array([0.5, 4.0]))
    assert out.converged, out.message
    best = solve(res, out.theta, EXACT)
    assert 2.0 * (out.cost - best.cost) < 0.01


def test_the_progress_reports_each_iterate_s_cost_without_evaluating_again():
    """The cost shown after each Jacobian is the residuals' at that point, taken from the
    evaluation the solver made there, not from another call of the residuals."""
    res = exponential(noise_seed=4, scale=0.01)
    calls, shown = [], []
    inner = res.residuals
    res.residuals = lambda z: calls.append(np.array(z)) or inner(z)
    out = solve(res, np.array([0.5, 4.0]), EXACT, lambda i, cost: shown.append(cost))
    assert out.converged and len(shown) == out.iterations >= 3
    assert len(calls) == out.evaluations + 1  # the start's check and the solver's own
    # each shown cost is that of a point the solver evaluated (by hand: 0.5 |r|^2)
    costs = {round(0.5 * float(inner(z) @ inner(z)), 9) for z in calls}
    assert all(round(c, 9) in costs for c in shown)
    assert shown[-1] == pytest.approx(out.cost, rel=1e-12)


def test_bounds_hold_and_an_active_bound_still_converges():
    res = exponential(lower=(0.0, 0.0), upper=(1.5, 5.0))
    out = solve(res, np.array([0.5, 1.0]), EXACT)
    assert out.converged, out.message
    assert out.theta[0] == pytest.approx(1.5, abs=1e-8)  # the bound is active
    assert 0.0 <= out.theta[1] <= 5.0


def test_not_converged_keeps_the_last_iterate():
    out = solve(exponential(), np.array([0.5, 4.0]), SolverSettings(max_iterations=1))
    assert not out.converged
    assert "without converging" in out.message
    assert out.theta.shape == (2,)
    assert np.isfinite(out.cost)


def test_a_start_without_finite_residuals_is_refused():
    res = SimpleNamespace(
        residuals=lambda z: np.array([np.nan]),
        jacobian=lambda z: np.ones((1, 1)),
        problem=SimpleNamespace(bounds=lambda: (np.array([-1.0]), np.array([1.0]))),
    )
    with pytest.raises(ValueError, match="not finite at the start"):
        solve(res, np.zeros(1))


def test_covariance_of_a_linear_model_is_the_textbook_one():
    rng = np.random.default_rng(1)
    x = np.column_stack([np.ones(40), np.linspace(0, 1, 40)])
    sigma = 0.3
    scales = np.array([2.0, 0.5])
    cov, ok = covariance(x, sigma**2, scales)
    expected = sigma**2 * np.linalg.inv(x.T @ x) * np.outer(scales, scales)
    np.testing.assert_allclose(cov, expected, rtol=1e-10)
    assert ok.all()
    corr = correlation(cov)
    assert corr[0, 0] == 1.0 and -1 < corr[0, 1] < 0
    # a column the residuals do not see: infinite std, marked, no effect on the others
    blind = np.column_stack([x, np.zeros(40)])
    cov3, ok3 = covariance(blind, sigma**2, np.append(scales, 1.0))
    assert list(ok3) == [True, True, False]
    assert math.isinf(cov3[2, 2]) and np.isnan(cov3[0, 2])
    np.testing.assert_allclose(cov3[:2, :2], expected, rtol=1e-10)
    del rng


def test_constrained_covariance_eliminates_the_constrained_unknowns():
    # y = a + b t with the extra unknown c tied to b by b - c = 0 and no data on c
    t = np.linspace(0, 1, 30)
    jac = np.column_stack([np.ones(30), t, np.zeros(30)])
    cons = np.array([[0.0, 1.0, -1.0]])
    cov, ok = covariance(jac, 1.0, np.ones(2), constraint_jacobian=cons)
    expected = np.linalg.inv(jac[:, :2].T @ jac[:, :2])
    np.testing.assert_allclose(cov, expected, rtol=1e-9)
    assert ok.all()


def test_depth_and_phase_by_the_delta_method():
    cov = np.diag([1e-4, 4e-4])
    depth, depth_std, phase, phase_std = depth_and_phase(0.5, 0.0, cov)
    assert depth == pytest.approx(0.5)
    assert depth_std == pytest.approx(0.01)
    assert phase == pytest.approx(0.0)
    assert phase_std == pytest.approx(0.02 / 0.5)
    assert math.isinf(depth_and_phase(0.0, 0.0, cov)[3])
    assert interval(1.0, 0.1, 0.95, 2.0) == pytest.approx((0.95, 1.0 + Z95 * 0.1))


def test_detection_limits():
    s = np.full(100, 0.5)
    assert linear_detection_limit(s) == pytest.approx(math.sqrt(3.8414588) / 5.0, rel=1e-6)
    # what a nuisance column absorbs does not count
    assert math.isinf(linear_detection_limit(s, nuisance_jacobian=np.ones((100, 1))))
    assert depth_detection_limit(s) == pytest.approx((3.8414588 / 25.0) ** 0.25, rel=1e-6)


def fit(name, k, chi2, n=1000, converged=True, tooth=None):
    unknowns = tuple(f"u{i}" for i in range(k))
    return CandidateFit(
        name, unknowns, {}, tooth, converged, "", chi2, chi2, n, n, math.sqrt(chi2 / n), 1, 0.0
    )


def test_model_selection_by_bic_with_evidence():
    # chi-square of the scaled residuals (known noise): 1000 samples
    fits = {
        "healthy": fit("healthy", 2, 1300.0),
        "localized fault": fit("localized fault", 3, 1000.0, tooth=0),
        "eccentricity": fit("eccentricity", 4, 1290.0),
        "both": fit("both", 5, 999.0, tooth=0),
    }
    verdict, evidence = compare(fits)
    assert verdict == "localized fault"
    rows = {e.candidate: e for e in evidence}
    n = 1000
    expected_delta = (6 - 4) * math.log(n) + (999.0 - 1000.0)  # the tooth counts
    assert rows["both"].delta_bic == pytest.approx(expected_delta)
    assert sum(e.bic_weight for e in evidence) == pytest.approx(1.0)
    assert rows["localized fault"].strength == "selected"
    assert rows["healthy"].strength == "very strong evidence against"
    # AIC's penalty is smaller: the extra unknowns of "both" pay less
    assert rows["both"].delta_aic < rows["both"].delta_bic
    assert bic_strength(1.0).startswith("not worth") and bic_strength(7.0).startswith("strong")


def test_unconverged_candidates_take_no_part():
    fits = {
        "healthy": fit("healthy", 2, 1300.0),
        "both": fit("both", 5, 500.0, converged=False),
    }
    verdict, evidence = compare(fits)
    assert verdict == "healthy"
    assert evidence[1].strength == "did not converge" and evidence[1].bic_weight == 0.0
    with pytest.raises(ValueError, match="no candidate model converged"):
        compare({"both": fit("both", 5, 500.0, converged=False)})
    with pytest.raises(ValueError, match="criterion='hqc'"):
        compare(fits, "hqc")


def test_covariance_with_a_noise_spectrum():
    """White spectrum: the textbook covariance; differenced noise: twice it at Nyquist."""
    m = 64
    x = np.column_stack([np.ones(m), np.cos(np.pi * np.arange(m))])  # mean and Nyquist
    white, _ = covariance(x, 1.0, np.ones(2))
    same, _ = covariance(x, 1.0, np.ones(2), spectrum=np.ones(m))
    np.testing.assert_allclose(same, white, rtol=1e-10, atol=1e-14)
    # e_k - e_(k-1) with unit e: spectrum 2 - 2 cos(omega), variance 2
    omega = 2 * np.pi * np.fft.fftfreq(m)
    differenced = 2.0 - 2.0 * np.cos(omega)
    colored, _ = covariance(x, 2.0, np.ones(2), spectrum=differenced)
    assert colored[1, 1] == pytest.approx(4.0 / m, rel=1e-9)  # 4 at Nyquist, not 2
    assert colored[0, 0] == pytest.approx(0.0, abs=1e-12)  # no power at order zero


def test_an_interval_holds_its_value_where_the_box_lets_the_value_past_the_bound():
    """A depth from two components each within 0.9 reached 0.917 and was reported with the
    interval [0.788, 0.9] (measured on a 0.99 sun fault, a figure crashed on it)."""
    low, high = interval(0.9166, 0.0656, 0.0, 0.9)
    assert low == pytest.approx(0.9166 - Z95 * 0.0656, rel=1e-12)
    assert high == 0.9166
    assert interval(0.5, 0.1, 0.0, 0.9) == pytest.approx((0.5 - 0.196, 0.5 + 0.196), rel=1e-4)
    assert interval(0.5, math.inf, 0.0, 0.9) == (0.0, 0.9)
