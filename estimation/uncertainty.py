"""Uncertainty of the estimates: covariance, standard deviations, intervals, correlations.

At the optimum, the covariance of the O(1) unknowns is ``s^2 (J^T J)^+`` with ``J`` the
Jacobian of the scaled residuals and ``s^2`` the residual variance in the same units,
``rss / (n - k)`` over the whole record; it is mapped to physical units by the scales. The
pseudo-inverse drops directions whose singular value is below ``1e-8`` of the largest: an
unknown with weight in such a direction gets an infinite standard deviation and is *not
identifiable* (the Jacobian does not see it). 95 % intervals are ``value +- 1.96 std``
(linearised, normal), clipped to the physical range.

The eccentricity is estimated as ``(a, b) = depth (cos phase, sin phase)``; depth and phase
follow by the delta method (``d depth = (a da + b db)/depth``, ``d phase = (a db - b da) /
depth^2``). Both degenerate as the depth goes to zero, where the carrier IAS stops depending
on (a, b) at first order: the recording's depth-squared signature gives the upper bound then
(:func:`depth_detection_limit`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "Z95",
    "covariance",
    "depth_and_phase",
    "depth_detection_limit",
    "interval",
    "linear_detection_limit",
]

Z95 = 1.959963984540054
"""Two-sided 95 % quantile of the standard normal [-]."""

CHI2_1_95 = 3.841458820694124
"""95 % quantile of chi-square with one degree of freedom [-]."""


def covariance(
    jacobian,
    residual_variance: float,
    scales: np.ndarray,
    rcond: float = 1e-8,
    constraint_jacobian=None,
    spectrum: np.ndarray | None = None,
):
    """Covariance of the physical unknowns, with the unidentifiable ones marked.

    Parameters
    ----------
    jacobian : ndarray or scipy.sparse matrix (m, K)
        Jacobian of the scaled residuals with respect to the O(1) unknowns; the first
        ``len(scales)`` of them are the parameters reported (the rest, e.g. multiple
        shooting's node states, are eliminated).
    residual_variance : float
        Residual variance in the residuals' units, ``sum r^2 / (n - k)`` [-].
    scales : ndarray (k,)
        Physical units per O(1) unit of each reported unknown.
    rcond : float
        Relative singular-value cut.
    constraint_jacobian : ndarray or sparse (p, K), optional
        Equality constraints ``C dz = 0`` the unknowns obey (continuity of multiple
        shooting): the covariance is that of the constrained problem, ``Z (Z^T J^T J Z)^+
        Z^T`` with ``Z`` a basis of the null space of ``C``.
    spectrum : ndarray (m,), optional
        Power spectrum of the residuals' noise at the m frequencies of the residual vector
        (FFT order, residual units: white noise of unit variance is all ones). With it the
        covariance is the sandwich ``J^+ C J^+T`` with ``C`` the circulant covariance of
        that spectrum (noise that is not white: the jitter of the encoder's edges rises
        towards the Nyquist order), scaled up by ``residual_variance / mean(spectrum)``
        when the residuals are larger than the noise (model error).

    Returns
    -------
    cov : ndarray (k, k)
        Covariance [physical units^2]; rows and columns of unidentifiable unknowns are inf
        on the diagonal and NaN off it.
    identifiable : ndarray of bool (k,)
    """
    d = np.asarray(scales, dtype=float)
    k = d.size
    if k == 0:
        return np.zeros((0, 0)), np.zeros(0, dtype=bool)
    total = jacobian.shape[1]
    if constraint_jacobian is None:
        basis = np.eye(total)
    else:
        c = constraint_jacobian
        c = c.toarray() if hasattr(c, "toarray") else np.asarray(c, dtype=float)
        _, sc, vt = np.linalg.svd(c, full_matrices=True)
        rank = int(np.sum(sc > 1e-12 * (sc[0] if sc.size else 1.0)))
        basis = vt[rank:].T
    reduced = jacobian @ basis
    reduced = reduced.toarray() if hasattr(reduced, "toarray") else np.asarray(reduced)
    _, s, vt = np.linalg.svd(reduced, full_matrices=False)
    keep = s > rcond * (s[0] if s.size and s[0] > 0 else 1.0)
    v = basis[:k] @ vt.T  # the reported unknowns along each singular direction
    if spectrum is None:
        cov_theta = (v[:, keep] / s[keep] ** 2) @ v[:, keep].T * residual_variance
    else:
        spec = np.asarray(spectrum, dtype=float)
        spec = spec * max(1.0, residual_variance / float(np.mean(spec)))
        u, _, _ = np.linalg.svd(reduced, full_matrices=False)
        u_hat = np.fft.fft(u[:, keep], axis=0)
        middle = np.real(u_hat.conj().T @ (spec[:, None] * u_hat)) / spec.size
        g = v[:, keep] / s[keep]
        cov_theta = g @ middle @ g.T
    lost = v[:, ~keep]
    identifiable = ~(np.abs(lost) > 1e-6).any(axis=1) if lost.size else np.ones(k, dtype=bool)
    cov = cov_theta * np.outer(d, d)
    bad = ~identifiable
    cov[bad, :] = np.nan
    cov[:, bad] = np.nan
    cov[bad, bad] = np.inf
    return cov, identifiable


def correlation(cov: np.ndarray) -> np.ndarray:
    """Correlation matrix of a covariance (NaN where a variance is infinite)."""
    std = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(std, std)
    corr[~np.isfinite(corr)] = np.nan
    finite = np.isfinite(std)
    corr[np.diag_indices_from(corr)] = np.where(finite, 1.0, np.nan)
    return corr


def interval(value: float, std: float, lower: float = -math.inf, upper: float = math.inf):
    """95 % interval ``value +- 1.96 std`` clipped to ``[lower, upper]``, widened to hold the
    value itself where a fit's box lets it past them (a depth from two components each
    within its bound reaches ``sqrt(2)`` times the bound: 0.917 for 0.9 was reported with
    the interval [0.788, 0.9], measured)."""
    lower, upper = min(lower, value), max(upper, value)
    if not math.isfinite(std):
        return (lower, upper)
    return (max(lower, value - Z95 * std), min(upper, value + Z95 * std))


def depth_and_phase(a: float, b: float, cov_ab: np.ndarray):
    """Depth and phase of the eccentricity with their standard deviations (delta method).

    Returns
    -------
    depth, depth_std : float
        [-].
    phase, phase_std : float
        [rad]; the phase std is inf at zero depth.
    """
    depth = math.hypot(a, b)
    phase = math.atan2(b, a)
    cov_ab = np.asarray(cov_ab, dtype=float)
    if not np.isfinite(cov_ab).all():
        return depth, math.inf, phase, math.inf
    if depth == 0.0:
        return 0.0, math.sqrt(max(cov_ab[0, 0], cov_ab[1, 1])), phase, math.inf
    g_depth = np.array([a, b]) / depth
    g_phase = np.array([-b, a]) / depth**2
    depth_std = math.sqrt(max(float(g_depth @ cov_ab @ g_depth), 0.0))
    phase_std = math.sqrt(max(float(g_phase @ cov_ab @ g_phase), 0.0))
    return depth, depth_std, phase, phase_std


def _project_out(vectors: np.ndarray, basis: np.ndarray | None) -> np.ndarray:
    if basis is None or basis.size == 0:
        return vectors
    q, _ = np.linalg.qr(basis)
    return vectors - q @ (q.T @ vectors)


def linear_detection_limit(signature: np.ndarray, nuisance_jacobian=None) -> float:
    """Size at which an effect linear in its size would raise chi-square by 3.84 (95 %).

    Parameters
    ----------
    signature : ndarray (m,)
        Change of the scaled residuals per unit size of the effect.
    nuisance_jacobian : ndarray (m, k), optional
        Jacobian of the other unknowns: the part of the signature they can absorb does not
        count.
    """
    raw = np.asarray(signature, dtype=float)
    s = _project_out(raw[:, None], nuisance_jacobian)[:, 0]
    norm = float(np.linalg.norm(s))
    if norm <= 1e-10 * float(np.linalg.norm(raw)):
        return math.inf
    return math.sqrt(CHI2_1_95) / norm


def depth_detection_limit(square_signature: np.ndarray, nuisance_jacobian=None) -> float:
    """Depth at which an eccentricity's depth-squared signature raises chi-square by 3.84.

    ``square_signature`` is the change of the scaled residuals per unit depth squared (the
    phase-independent part, which dominates at small depth); the bound is
    ``(3.84 / |P s|^2)^(1/4)`` with ``P`` projecting out what the nuisance unknowns absorb.
    """
    raw = np.asarray(square_signature, dtype=float)
    s = _project_out(raw[:, None], nuisance_jacobian)[:, 0]
    norm = float(np.linalg.norm(s))
    if norm <= 1e-10 * float(np.linalg.norm(raw)):
        return math.inf
    return (CHI2_1_95 / norm**2) ** 0.25
