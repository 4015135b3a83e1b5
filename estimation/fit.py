"""One fit: the weighted residuals of a problem, solved by scipy's trust-region least squares.

The residual of phase j of the period average is ``(predicted_j - mean_j) / sigma_j`` with
``sigma_j^2 = noise^2 / count_j + floor^2``: the recording's noise over the intervals averaged
into the phase, and the model's numerical floor (:func:`.preparation.numerical_floor`), the
same in every period. The Jacobian is exact (:mod:`.prediction`), so a standard solver and its
standard stopping rules suffice: ``scipy.optimize.least_squares`` with the trust-region
reflective method and box bounds. Where the model has no stable orbit (a depth that makes a
stiffness vanish) the residuals are not finite, and the trust region shrinks.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

__all__ = ["FitOutcome", "PeriodicResiduals", "SolverSettings", "solve"]


@dataclass(frozen=True)
class SolverSettings:
    """Stopping rules of :func:`solve` (scipy's ``least_squares``).

    Attributes
    ----------
    max_iterations : int
        Residual evaluations allowed per fit [-]. The paper's fits converge in 5-20; an
        eccentricity on a four- or five-planet set creeps (its phase is weakly told, the
        cost far from quadratic: 37 evaluations from chi-square 1023 to 964.7 on a
        30/22/75 set); at 80, 9 of 40 five-planet draws stopped unconverged and the two
        retried at 160 converged in 88 and 128 to right verdicts (docs/performance.md
        section 3), so the allowance is 160. A fit that converged within 80 stops where it did.
    chi_square_tolerance : float
        The fit has converged when an iteration lowers chi-square by less than this, or by
        less than a millionth of the chi-square itself [-] (scipy's ``ftol``): a hundredth of
        a unit moves the estimates by about a tenth of their standard deviations, and a
        millionth of a candidate's chi-square far above the noise changes nothing a model
        selection or a bound reads from it.
    xtol, gtol : float
        scipy's tolerances on the step and the scaled gradient [-].
    """

    max_iterations: int = 160
    chi_square_tolerance: float = 1e-2
    xtol: float = 1e-8
    gtol: float = 1e-8

    def __post_init__(self) -> None:
        value = self.max_iterations
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
            raise ValueError(f"max_iterations={value!r} must be an integer >= 1")
        tol = self.chi_square_tolerance
        if isinstance(tol, bool) or not (isinstance(tol, int | float) and 0 < tol < math.inf):
            raise ValueError(f"chi_square_tolerance={tol!r} must be a positive number")
        for name in ("xtol", "gtol"):
            tol = getattr(self, name)
            if isinstance(tol, bool) or not (isinstance(tol, int | float) and 0 < tol < 1):
                raise ValueError(f"{name}={tol!r} must be a number in (0, 1)")


@dataclass(frozen=True)
class FitOutcome:
    """Where a fit ended.

    Attributes
    ----------
    theta : ndarray
        The last iterate (the estimate when ``converged``).
    residuals : ndarray
    jacobian : ndarray
        At ``theta``.
    cost : float
        ``1/2 ||r||^2``.
    converged : bool
    message : str
    iterations : int
        Jacobian evaluations.
    evaluations : int
        Residual evaluations.
    seconds : float
    """

    theta: np.ndarray
    residuals: np.ndarray
    jacobian: np.ndarray
    cost: float
    converged: bool
    message: str
    iterations: int
    evaluations: int
    seconds: float = field(default=0.0)


class PeriodicResiduals:
    """Weighted residuals and their Jacobian for one problem against a period average.

    Parameters
    ----------
    problem : EstimationProblem
    prediction : PeriodicPrediction
    average : PeriodicAverage
        The record's phase means.
    noise : float
        RMS noise of one interval [rad/s].
    floor : float
        The model's numerical floor [rad/s rms].
    """

    def __init__(self, problem, prediction, average, noise: float, floor: float = 0.0):
        if average.lines != prediction.lines:
            raise ValueError(
                f"the average has {average.lines} phases, the model's period {prediction.lines}"
            )
        if not (math.isfinite(noise) and noise > 0):
            raise ValueError(f"{noise=} rad/s must be a finite number > 0")
        if not (math.isfinite(floor) and floor >= 0.0):
            raise ValueError(f"{floor=} rad/s must be a finite number >= 0")
        self.problem = problem
        self.prediction = prediction
        self.average = average
        self.noise = float(noise)
        self.floor = float(floor)
        self.weights = average.weights(self.noise, self.floor)

    @property
    def n_samples(self) -> int:
        """Intervals of the record behind the average."""
        return self.average.n_samples

    @property
    def estimation_problem(self):
        """The problem whose unknowns are reported (here the whole problem)."""
        return self.problem

    @property
    def statistic_samples(self) -> int:
        """Residuals behind the chi-square: the phases that hold an interval."""
        return self.average.observed

    def predicted(self, theta) -> np.ndarray:
        """Predicted IAS by phase [rad/s] (NaN without a stable orbit)."""
        p, encoder_offset, ias_offset = self.problem.model_parameters(theta)
        return self.prediction.ias(p, encoder_offset) + ias_offset

    def residuals(self, theta) -> np.ndarray:
        """``(predicted - mean) / sigma`` by phase [-]."""
        return self.weights * (self.predicted(theta) - self.average.mean)

    def jacobian(self, theta) -> np.ndarray:
        """``d residuals / d theta`` (L x k), exact."""
        problem = self.problem
        p, encoder_offset, _ = problem.model_parameters(theta)
        model_names = [n for n in problem.names if n != "ias_offset"]
        columns = np.zeros((self.average.lines, problem.size))
        if model_names:
            _, derivative = self.prediction.jacobian(p, encoder_offset, model_names)
            for i, name in enumerate(model_names):
                columns[:, problem.names.index(name)] = derivative[:, i]
        if "ias_offset" in problem.names:
            columns[:, problem.names.index("ias_offset")] = 1.0
        return self.weights[:, None] * columns * problem.scales()[None, :]

    def chi_square(self, theta) -> float:
        """``sum r^2`` [-]."""
        r = self.residuals(theta)
        return float(r @ r)

    def full_sum_of_squares(self, theta) -> float:
        """Sum of squared IAS residuals over the whole record [rad^2/s^2]."""
        between = float(
            np.sum(self.average.counts * (self.predicted(theta) - self.average.mean) ** 2)
        )
        return self.average.within_sum_of_squares + between

    def residual_spectrum(self, theta=None) -> np.ndarray | None:
        """Noise spectrum of the residuals (residual units) from the period scatter."""
        spectrum = self.average.spectrum
        if spectrum is None:
            return None
        periods = self.average.periods
        floor = periods * self.floor**2
        return (spectrum + floor) / (self.noise**2 + floor)


RELATIVE_TOLERANCE = 1e-6
"""Chi-square gains below this fraction of the chi-square count as converged [-]."""


def _ftol(chi_square_tolerance: float, cost: float) -> float:
    """scipy's relative ``ftol`` for gains below ``chi_square_tolerance`` or a millionth."""
    absolute = 0.5 * chi_square_tolerance / max(cost, 1e-300)
    return float(np.clip(max(absolute, RELATIVE_TOLERANCE), 1e-15, 0.1))


def solve(
    res, theta0, settings=None, callback=None, x_scale=1.0, method="trf", expected=None
) -> FitOutcome:
    """Fit ``res`` (``residuals``, ``jacobian``, ``problem.bounds``) from ``theta0``.

    ``callback(iteration, cost)`` after every Jacobian evaluation; ``x_scale`` as scipy's
    (the unknowns are O(1) already: 1). A start outside the bounds is moved into them; a
    non-finite start raises ValueError. ``expected``: the chi-square the fit is expected to
    end near (the residuals' count, for a model that explains them to their noise); scipy's
    relative ``ftol`` is then set from it where the start's is larger, so that the
    :attr:`SolverSettings.chi_square_tolerance` holds at the end and not only at the start
    (from a start 200 times the noise's chi-square, the start's rule asks a gain 200 times
    smaller).
    """
    s = settings or SolverSettings()
    began = time.perf_counter()
    lower, upper = res.problem.bounds()
    span = np.where(np.isfinite(upper - lower), upper - lower, 1.0)
    x0 = np.clip(np.asarray(theta0, dtype=float), lower + 1e-10 * span, upper - 1e-10 * span)
    count = {"jacobians": 0}
    recent = {}  # the last few residuals by their point: the progress's cost at no evaluation

    def residuals(theta):
        r = res.residuals(theta)
        recent[np.asarray(theta, dtype=float).tobytes()] = r
        while len(recent) > 4:
            recent.pop(next(iter(recent)))
        return r

    def jacobian(theta):
        count["jacobians"] += 1
        jac = res.jacobian(theta)
        if callback is not None:
            r = recent.get(np.asarray(theta, dtype=float).tobytes())
            r = res.residuals(theta) if r is None else r
            callback(count["jacobians"], 0.5 * float(r @ r))
        return jac

    r0 = res.residuals(x0)
    if not np.all(np.isfinite(r0)):
        raise ValueError("the residuals are not finite at the start (no stable orbit there)")
    if x0.size == 0:
        return FitOutcome(
            x0,
            r0,
            np.zeros((r0.size, 0)),
            0.5 * float(r0 @ r0),
            True,
            "nothing to fit",
            0,
            1,
            time.perf_counter() - began,
        )
    result = least_squares(
        residuals,
        x0,
        jac=jacobian,
        bounds=(lower, upper) if method != "lm" else (-np.inf, np.inf),
        method=method,
        ftol=_ftol(s.chi_square_tolerance, 0.5 * min(float(r0 @ r0), expected or math.inf)),
        xtol=s.xtol,
        gtol=s.gtol,
        max_nfev=s.max_iterations,
        x_scale=x_scale,
    )
    converged = result.status > 0
    message = (
        result.message
        if converged
        else (f"stopped after {result.nfev} evaluations without converging ({result.message})")
    )
    return FitOutcome(
        theta=result.x,
        residuals=result.fun,
        jacobian=result.jac,
        cost=float(result.cost),
        converged=converged,
        message=message,
        iterations=int(result.njev or 0),
        evaluations=int(result.nfev),
        seconds=time.perf_counter() - began,
    )
