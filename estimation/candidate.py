"""One candidate model's fit as a result: values, statistics, uncertainty."""

from __future__ import annotations

import math

import numpy as np

from .result import CandidateFit
from .uncertainty import correlation, covariance

__all__ = ["candidate_fit"]


def candidate_fit(name, res, outcome, tooth, starts, seconds) -> CandidateFit:
    """A :class:`CandidateFit` from a solver outcome (periodic or multiple shooting)."""
    problem = res.estimation_problem
    k = problem.size
    theta = np.asarray(outcome.z)[:k]
    values = problem.values(theta)
    rss = res.full_sum_of_squares(outcome.z)
    chi2 = res.chi_square(outcome.z)
    m = res.statistic_samples
    n = res.n_samples
    dof = k + (1 if tooth is not None else 0)
    # the residuals are in units of their known scale (noise and numerical floor): inflated
    # when the fit is worse than that, never shrunk below it (a noise-free record's chi-square
    # per degree of freedom of 0.03 claimed intervals 6 times too narrow, measured)
    variance = max(chi2 / max(m - dof, 1), 1.0)
    cov = corr = None
    std = {}
    if outcome.converged:
        constraints = None
        if outcome.constraints.size:
            constraints = res.constraint_jacobian(outcome.z)
        spectrum = res.residual_spectrum(outcome.z) if hasattr(res, "residual_spectrum") else None
        cov, _ = covariance(
            outcome.jacobian,
            variance,
            problem.scales(),
            constraint_jacobian=constraints,
            spectrum=spectrum,
        )
        std = {u: float(math.sqrt(cov[i, i])) for i, u in enumerate(problem.names)}
        corr = correlation(cov)
    promised = 2.0 * outcome.predicted_optimum
    return CandidateFit(
        candidate=name,
        unknowns=problem.names,
        values=values,
        fault_tooth=tooth,
        converged=outcome.converged,
        message=outcome.message,
        rss=rss,
        chi_square=chi2,
        statistic_samples=m,
        n_samples=n,
        residual_rms=math.sqrt(rss / n),
        iterations=outcome.iterations,
        seconds=seconds,
        std=std,
        covariance=cov,
        correlation=corr,
        starts=tuple(starts),
        promised_chi_square=promised if math.isfinite(promised) else math.nan,
    )
