"""Gauss-Newton with Levenberg-Marquardt damping, box bounds and equality constraints.

Minimises ``1/2 ||r(z)||^2`` subject to ``c(z) = 0`` (the continuity of multiple shooting;
none in the periodic mode) and ``lower <= z <= upper``, with the Gauss-Newton Hessian
``J^T J`` of the residuals: each iteration solves the linearised problem

    min_d 1/2 ||r + J d||^2 + mu/2 ||D d||^2   s.t.   c + C d = 0,

by its KKT system (dense: a few hundred unknowns at most), ``D^2 = diag(J^T J)`` (Marquardt's
scaling), variables at a bound with the gradient pushing outwards held there (an active set),
and the step projected into the bounds. A step is taken when it reduces the exact-penalty
merit ``1/2 ||r||^2 + rho ||c||_1`` (violations within ``constraint_tolerance`` not
counted: they are the integrator's noise) by at least 1e-4 of what the linear model predicted;
``mu`` follows Nielsen's rule.

Convergence, tested with a fresh Jacobian:

* *statistical*: the undamped Gauss-Newton step of the linearised problem would lower the
  cost by less than ``cost_tolerance + residual_noise ||r||`` with the constraints met to
  ``constraint_tolerance``. The residuals are in units of the noise rms, so
  ``cost_tolerance = 1e-2`` stops where the remaining improvement is a hundredth of one unit
  of chi-square: the estimates are then within about 0.15 standard deviations of the
  optimum, inside their intervals. The second term is the floor set by the residuals' own
  noise (CVODES's step pattern moves with the parameters: about 1e-3 ||r|| in the cost,
  measured), below which a finite-difference Jacobian cannot see;
* *gradient*: the largest cosine between a free Jacobian column and the residual is below
  ``gradient_tolerance``;
* *noise floor*: a nearly undamped step (``mu <= 1``) lowered the cost by less than the
  statistical tolerance (the iterate before it is kept, where the Jacobian was evaluated), or
  no damping finds a lower cost while the last step gained less than it.

A direction along which the residuals do not depend on the unknowns (a zero eccentricity's
phase, a healthy tooth's position) predicts no improvement and so does not stall
convergence; it is left where it is and reported as not identifiable by
:mod:`.uncertainty`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["GaussNewtonSettings", "SolverOutcome", "fit_residuals", "gauss_newton"]


@dataclass(frozen=True)
class GaussNewtonSettings:
    """Tolerances and limits.

    Attributes
    ----------
    max_iterations : int
        Jacobian evaluations allowed [-].
    cost_tolerance : float
        Statistical stop: predicted cost decrease of the Gauss-Newton step [chi-square units].
    gradient_tolerance : float
        Largest cosine between a free Jacobian column and the residual vector [-].
    constraint_tolerance : float
        Largest violation of ``c = 0`` at convergence [unit of c] (for multiple shooting's
        scaled states 1e-5 moves the IAS by about 1e-5 rad/s; the gaps' own floor, set by
        finite differences of the integrator, is about 2e-6, measured).
    initial_damping : float
        ``mu`` at the start [-] (it multiplies Marquardt's ``diag(J^T J)``).
    residual_noise : float
        Relative noise of the residuals (an adaptive integrator's step pattern moves with
        the parameters): improvements below ``residual_noise * ||r||`` are not pursued [-].
    max_rejections : int
        Consecutive rejected steps (damping raised each time) before giving up [-].
    """

    max_iterations: int = 40
    cost_tolerance: float = 1e-2
    gradient_tolerance: float = 1e-7
    constraint_tolerance: float = 1e-5
    initial_damping: float = 1e-3
    residual_noise: float = 1e-3
    max_rejections: int = 6

    def __post_init__(self) -> None:
        if isinstance(self.max_iterations, bool) or int(self.max_iterations) < 1:
            raise ValueError(f"max_iterations={self.max_iterations!r} must be >= 1")
        for name in ("cost_tolerance", "gradient_tolerance", "constraint_tolerance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}={value!r} must be a positive number")


@dataclass(frozen=True)
class SolverOutcome:
    """Where Gauss-Newton ended.

    Attributes
    ----------
    z : ndarray
        The last iterate (the estimate when ``converged``).
    residuals : ndarray
        Residuals there.
    jacobian : ndarray or None
        Their (evaluated) Jacobian at ``z`` when ``converged``; otherwise the last
        linearisation's, or None.
    constraints : ndarray
        Constraint values there (empty without constraints).
    cost : float
        ``1/2 ||r||^2``.
    converged : bool
        True when a convergence test passed.
    message : str
        Which test, or why it stopped.
    iterations : int
        Linearisations (each with an evaluated Jacobian).
    evaluations : int
        Residual evaluations.
    jacobians : int
        Jacobian evaluations.
    predicted_optimum : float
        The cost the last linearisation promised at its Gauss-Newton step, ``cost -
        predicted decrease`` (what a multistart ranks unfinished starts by).
    seconds : float
        Wall time [s].
    history : tuple of float
        Cost after each accepted step.
    """

    z: np.ndarray
    residuals: np.ndarray
    jacobian: np.ndarray
    constraints: np.ndarray
    cost: float
    converged: bool
    message: str
    iterations: int
    evaluations: int
    seconds: float
    history: tuple = field(default=())
    jacobians: int = 0
    predicted_optimum: float = math.nan


def _dense(matrix) -> np.ndarray:
    """A dense array of a numpy or scipy.sparse matrix."""
    return matrix.toarray() if hasattr(matrix, "toarray") else np.asarray(matrix, dtype=float)


def _seen_decrease(jf, cf, r, noise) -> float:
    """Cost decrease the Gauss-Newton step predicts along directions above the noise.

    The columns are divided by their noise; within the null space of the (equally scaled)
    constraints, directions with a singular value below 3 are noise-made and left out.
    """
    scaled = jf.multiply(1.0 / noise[None, :]).tocsc() if hasattr(jf, "multiply") else jf / noise
    if cf.shape[0]:
        _, sc, vt = np.linalg.svd(cf / noise, full_matrices=True)
        rank = int(np.sum(sc > 1e-12 * (sc[0] if sc.size else 1.0)))
        reduced = _dense(scaled @ vt[rank:].T)
    else:
        reduced = _dense(scaled)
    u, sv, _ = np.linalg.svd(reduced, full_matrices=False)
    seen = u[:, sv > 3.0]
    return 0.5 * float(np.sum((seen.T @ r) ** 2))


def _solve_kkt(h, g, big_c, c):
    """Step of ``min g.d + d.H.d/2  s.t.  c + C d = 0`` and the multipliers.

    The system is equilibrated (every unknown by the norm of its Hessian and constraint
    column, every constraint by its row) and solved in the least-squares sense with singular
    values below 1e-12 of the largest cut: a direction that moves neither the residuals nor
    the constraints (the undamped Hessian of multiple shooting has one, a rigid rotation of
    the first node's state that the encoder hardly sees) then gets no step, where an exact
    solve returned a step of 1e7 and a negative predicted decrease (measured).
    """
    k = h.shape[0]
    m = big_c.shape[0]
    if m == 0:
        d = np.linalg.lstsq(h, -g, rcond=1e-14)[0]
        return d, np.zeros(0)
    column = np.sqrt(np.diag(h) + np.sum(big_c**2, axis=0))
    sx = 1.0 / np.where(column > 0, column, 1.0)
    row = np.linalg.norm(big_c * sx[None, :], axis=1)
    sy = 1.0 / np.where(row > 0, row, 1.0)
    kkt = np.zeros((k + m, k + m))
    kkt[:k, :k] = h * np.outer(sx, sx)
    kkt[:k, k:] = (big_c * sy[:, None] * sx[None, :]).T
    kkt[k:, :k] = kkt[:k, k:].T
    rhs = np.concatenate([-g * sx, -c * sy])
    sol = np.linalg.lstsq(kkt, rhs, rcond=1e-12)[0]
    return sol[:k] * sx, sol[k:] * sy


def gauss_newton(
    residuals: Callable[[np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray],
    z0: np.ndarray,
    *,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
    project: Callable[[np.ndarray], np.ndarray] | None = None,
    constraints: Callable[[np.ndarray], np.ndarray] | None = None,
    constraint_jacobian: Callable[[np.ndarray], np.ndarray] | None = None,
    settings: GaussNewtonSettings | None = None,
    callback: Callable[[int, float, np.ndarray], None] | None = None,
    column_noise: Callable[[], np.ndarray] | None = None,
    noise_level: Callable[[], float | None] | None = None,
) -> SolverOutcome:
    """Solve a bounded, optionally constrained nonlinear least-squares problem.

    Parameters
    ----------
    residuals, jacobian : callable
        ``r(z)`` (m,) and ``J(z)`` (m, k), a numpy array or a scipy.sparse matrix (multiple
        shooting's block structure). ``jacobian`` is always called at a point where
        ``residuals`` was just called (implementations may cache).
    z0 : ndarray (k,)
        Start.
    lower, upper : ndarray (k,), optional
        Box bounds (``-inf``/``inf`` for none).
    project : callable, optional
        Maps a point into the feasible set (default: clipping into the box).
    constraints, constraint_jacobian : callable, optional
        ``c(z)`` (p,) and ``C(z)`` (p, k) of the equality constraints.
    settings : GaussNewtonSettings, optional
    callback : callable, optional
        ``callback(iteration, cost, z)`` after every Jacobian evaluation.
    column_noise : callable, optional
        ``column_noise() -> (k,)``: expected norm of the noise in each Jacobian column (a
        finite difference of noisy residuals). Directions of ``J / noise`` (within the null
        space of the constraints) with a singular value below 3 are noise and are left out
        of the convergence test's predicted decrease: otherwise a parameter the residuals
        barely depend on (a vanishing eccentricity) shows phantom improvements.
    noise_level : callable, optional
        ``noise_level() -> float or None``: rms noise of one residual's evaluation [residual
        units] (the prediction's own integration error, which moves with the parameters).
        The cost cannot be resolved below about ``noise_level * ||r||``; that replaces
        ``settings.residual_noise * ||r||`` in the tolerances when larger. On a noise-free
        recording the residuals are in units of the prediction's numerical floor, the
        evaluation noise is about one unit, and without this the fits stopped with "no step
        lowers the cost" a unit of chi-square from the floor (issue 9).

    Returns
    -------
    SolverOutcome
        Also when it did not converge (``converged`` False, the last iterate kept).
    """
    s = settings or GaussNewtonSettings()
    start = time.perf_counter()
    z = np.array(z0, dtype=float)
    k = z.size
    lo = np.full(k, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    hi = np.full(k, np.inf) if upper is None else np.asarray(upper, dtype=float)

    def feasible(x):
        x = np.clip(x, lo, hi)
        return x if project is None else project(x)

    def cons(x):
        return np.zeros(0) if constraints is None else np.asarray(constraints(x), dtype=float)

    z = feasible(z)
    r = np.asarray(residuals(z), dtype=float)
    c = cons(z)
    evaluations = 1
    if not (np.isfinite(r).all() and np.isfinite(c).all()):
        raise ValueError("the residuals are not finite at the starting point")
    rho = 1.0

    def excess(c):
        # the penalty counts violations beyond the tolerance only: below it they are the
        # integrator's noise (2e-6 per gap, measured), and with rho ~ 5e4 that noise alone
        # moved the merit by several units, rejecting steps that lowered the cost
        return float(np.sum(np.maximum(np.abs(c) - s.constraint_tolerance, 0.0)))

    mu = None
    nu = 2.0
    history = [0.5 * float(r @ r)]
    small_steps = 0  # accepted near-Gauss-Newton steps that lowered the cost below the floor
    promised = math.nan
    message = f"stopped after {s.max_iterations} iterations without converging"
    converged = False
    big_j = None
    jacobians = 0
    iteration = 0
    for iteration in range(1, s.max_iterations + 1):
        if big_j is None:
            big_j = jacobian(z)
            if not hasattr(big_j, "toarray"):
                big_j = np.asarray(big_j, dtype=float)
            jacobians += 1
        big_c = np.zeros((0, k)) if constraint_jacobian is None else _dense(constraint_jacobian(z))
        cost = 0.5 * float(r @ r)
        if callback is not None:
            callback(iteration, cost, z)
        g = big_j.T @ r
        at_lower = np.isfinite(lo) & (z <= np.where(np.isfinite(lo), lo, 0.0) + 1e-12) & (g > 0)
        at_upper = np.isfinite(hi) & (z >= np.where(np.isfinite(hi), hi, 0.0) - 1e-12) & (g < 0)
        free = ~(at_lower | at_upper)
        jf = big_j[:, free]
        cf = big_c[:, free]
        r_norm = math.sqrt(2.0 * cost)
        violation = float(np.max(np.abs(c))) if c.size else 0.0
        hessian = _dense(jf.T @ jf)
        column_norms = np.sqrt(np.diag(hessian))
        # gaps within the tolerance are the integrator's noise: the steps keep them (linearly)
        # as they are instead of chasing them, which with large multipliers can cost more
        # chi-square than the step gains and hide what is left to gain
        target = np.where(np.abs(c) > s.constraint_tolerance, c, 0.0) if c.size else c
        d_gn, _ = _solve_kkt(hessian, g[free], cf, target)
        predicted_gn = -(g[free] @ d_gn + 0.5 * d_gn @ hessian @ d_gn)
        promised = cost - predicted_gn
        if column_noise is not None and free.any():
            predicted_gn = min(predicted_gn, _seen_decrease(jf, cf, r, column_noise()[free]))
        feasible_now = violation <= s.constraint_tolerance
        level = noise_level() if noise_level is not None else None
        relative = max(s.residual_noise, level or 0.0)
        tolerance = s.cost_tolerance + relative * r_norm
        if feasible_now and predicted_gn <= tolerance:
            converged = True
            message = (
                f"converged: the Gauss-Newton step would lower the cost by {predicted_gn:.3g} "
                f"(< {tolerance:.3g})"
            )
            break
        cosine = (
            float(np.max(np.abs(g[free]) / np.maximum(column_norms * r_norm, 1e-300)))
            if free.any() and r_norm > 0
            else 0.0
        )
        if feasible_now and c.size == 0 and cosine <= s.gradient_tolerance:
            converged = True
            message = f"converged: gradient cosine {cosine:.3g} (< {s.gradient_tolerance:g})"
            break
        diagonal = np.maximum(
            np.diag(hessian), 1e-12 * max(float(np.max(np.diag(hessian))), 1e-300)
        )
        if mu is None:
            mu = s.initial_damping  # relative to Marquardt's diagonal: dimensionless
        merit = cost + rho * excess(c)
        accepted = False
        for _ in range(s.max_rejections):
            d = np.zeros(k)
            step, multipliers = _solve_kkt(hessian + mu * np.diag(diagonal), g[free], cf, target)
            d[free] = step
            if multipliers.size:
                rho = max(rho, 1.1 * float(np.max(np.abs(multipliers))))
                merit = cost + rho * excess(c)
            trial = feasible(z + d)
            taken = trial - z
            jd = big_j @ taken
            predicted = -(g @ taken + 0.5 * jd @ jd)
            linear_violation = c + big_c @ taken if c.size else c
            predicted += rho * (excess(c) - excess(linear_violation))
            r_trial = np.asarray(residuals(trial), dtype=float)
            c_trial = cons(trial)
            evaluations += 1
            if np.isfinite(r_trial).all() and np.isfinite(c_trial).all():
                merit_trial = 0.5 * float(r_trial @ r_trial) + rho * excess(c_trial)
                actual = merit - merit_trial
                if predicted > 0 and actual >= 1e-4 * predicted:
                    ratio = actual / predicted
                    undamped = mu <= 1.0  # close to the Gauss-Newton step itself
                    mu *= max(1.0 / 3.0, 1.0 - (2.0 * ratio - 1.0) ** 3)
                    nu = 2.0
                    previous = (z, r, c, big_j)
                    big_j = None
                    z, r, c = trial, r_trial, c_trial
                    history.append(0.5 * float(r @ r))
                    # the cost's own decrease (the penalty moves with the gaps' noise)
                    lowered = cost - 0.5 * float(r @ r)
                    small_steps = small_steps + 1 if lowered < tolerance and undamped else 0
                    accepted = True
                    break
            mu *= nu
            nu *= 2.0
        if accepted and small_steps >= 1 and feasible_now:
            # stay where the Jacobian was evaluated: the step changed the cost by less than
            # the residuals' noise
            z, r, c, big_j = previous
            history.append(0.5 * float(r @ r))
            converged = True
            message = (
                f"converged at the noise floor of the residuals: a nearly undamped Gauss-Newton "
                f"step lowered the cost by less than {tolerance:.3g}"
            )
            break
        if not accepted:
            # the linear model and the function disagree at every damping: the residuals'
            # own noise (finite differences of an adaptive integrator) sets this floor
            last = history[-2] - history[-1] if len(history) >= 2 else math.inf
            if feasible_now and (predicted_gn <= 10.0 * tolerance or last < tolerance):
                converged = True
                message = (
                    f"converged at the noise floor of the residuals: no step lowers the cost; "
                    f"the Gauss-Newton step predicted {predicted_gn:.3g}"
                )
            else:
                message = (
                    f"no step lowers the cost after {s.max_rejections} damping increases "
                    f"(the Gauss-Newton step predicted {predicted_gn:.3g})"
                )
            break
    return SolverOutcome(
        z=z,
        residuals=r,
        jacobian=big_j,
        constraints=c,
        cost=0.5 * float(r @ r),
        converged=converged,
        message=message,
        iterations=iteration,
        evaluations=evaluations,
        seconds=time.perf_counter() - start,
        history=tuple(history),
        jacobians=jacobians,
        predicted_optimum=promised,
    )


def fit_residuals(res, z0, settings=None, callback=None) -> SolverOutcome:
    """:func:`gauss_newton` on a residuals object of the periodic or multiple-shooting mode.

    ``res`` gives ``residuals``, ``jacobian``, ``column_noise`` and ``problem`` (its
    ``bounds()`` and ``project``); a multiple-shooting one also ``constraints`` and
    ``constraint_jacobian``.
    """
    lower, upper = res.problem.bounds()
    return gauss_newton(
        res.residuals,
        res.jacobian,
        z0,
        lower=lower,
        upper=upper,
        project=res.problem.project,
        constraints=getattr(res, "constraints", None),
        constraint_jacobian=getattr(res, "constraint_jacobian", None),
        settings=settings,
        callback=callback,
        column_noise=getattr(res, "column_noise", None),
        noise_level=getattr(res, "noise_level", None),
    )
