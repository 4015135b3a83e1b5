"""Starts for the fits, seeded from the recording, and the multistart itself.

The fault tooth is discrete. ``fault_tooth`` is real-valued in the model, but between two
teeth it does not move a physical fault: the stiffness drop slides against the pair's own
engagement, and the carrier IAS of a fault "at tooth 0.3" is not the record of tooth 0
shifted (its signature lives mostly at 1100-1250 orders, near the encoder's Nyquist order,
where a shift of a fraction of a line changes it entirely). The cost has local minima a few
hundredths of a tooth apart. So the tooth is fixed at an integer in each fit, and the
multistart runs over teeth: every tooth's signature (the change of the predicted IAS for a
given loss there) is correlated with the healthy fit's residual, with what the nuisance
unknowns can absorb projected out; the best teeth are fitted.

The eccentricity phase is continuous and smooth, but the carrier IAS depends on it only
through ``depth^3`` terms of period 360/N degrees, on top of a phase-independent
``depth^2`` term. Three evaluations at one depth and phases 0, 40, 80 degrees separate the
two (``U`` and the third harmonic ``H`` in the phase), and a grid over depth and phase of
``(D/d0)^2 U + (D/d0)^3 Re(H exp(3 i phase))`` against the healthy residual gives the starts.

The sun offset's transmission error acts at first order (:func:`offset_seeds`): two probes,
one per component, give its signature, and the linear least-squares step from the healthy
fit is the start.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from planetias.model.dynamics import PARAMETER_INDEX

from .periodic_fit import PeriodicResiduals
from .solve import GaussNewtonSettings, fit_residuals

__all__ = [
    "EccentricitySeeds",
    "FaultScore",
    "Start",
    "eccentricity_seeds",
    "fault_scores",
    "multistart",
    "offset_seeds",
]

_PROBE_LOSS = 0.3
_PROBE_DEPTH = 0.5
_PROBE_PHASES_DEG = (0.0, 40.0, 80.0)
_PROBE_OFFSET_UM = 10.0


@dataclass(frozen=True)
class FaultScore:
    """What a fault on one tooth would explain of the healthy fit's residual.

    Attributes
    ----------
    tooth : int
    chi2_decrease : float
        Linearised decrease of chi-square with the loss at its best value [-].
    loss : float
        That best loss [-] (may be negative: then the tooth is no candidate).
    signature : ndarray
        Scaled residual change per unit loss.
    """

    tooth: int
    chi2_decrease: float
    loss: float
    signature: np.ndarray


@dataclass(frozen=True)
class EccentricitySeeds:
    """Starts for the eccentricity and its depth-squared signature.

    Attributes
    ----------
    starts : tuple of (depth, phase_rad)
        Best grid points, best first [-], [rad].
    chi2_decrease : tuple of float
        Their linearised chi-square decrease [-].
    square_signature : ndarray or None
        Scaled residual change per unit depth squared (phase-independent part; Eq. 14's
        modulation).
    linear_signatures : ndarray (m, 2) or None
        Scaled residual changes per um of the offset's two components (transmission error).
    """

    starts: tuple
    chi2_decrease: tuple
    square_signature: np.ndarray | None
    linear_signatures: np.ndarray | None = None


def _project(vectors: np.ndarray, basis: np.ndarray | None) -> np.ndarray:
    if basis is None or basis.size == 0:
        return vectors
    q, _ = np.linalg.qr(basis)
    return vectors - q @ (q.T @ vectors)


def _signatures(res: PeriodicResiduals, theta: np.ndarray, changes: list[dict]) -> list:
    """Scaled residual changes for parameter changes ``{name: value}`` of the model vector."""

    p0, offset, _ = res.problem.model_parameters(theta)
    start = res.orbit_start(theta)
    ps = [p0]
    for change in changes:
        p = p0.copy()
        for name, value in change.items():
            p[PARAMETER_INDEX[name]] = value
        ps.append(p)
    ias, _ = res.periodic.predict_from(ps, [offset] * len(ps), [start] * len(ps), 2)
    return [res.weights * (y - ias[0]) for y in ias[1:]]


def fault_scores(
    res: PeriodicResiduals, theta: np.ndarray, jacobian: np.ndarray, teeth
) -> list[FaultScore]:
    """Score a fault on each of ``teeth`` against the residual of a fit without one.

    Parameters
    ----------
    res : PeriodicResiduals
        The fit without a fault (its problem estimates no stiffness loss).
    theta : ndarray
        Its optimum.
    jacobian : ndarray
        Its Jacobian there (what the nuisance unknowns absorb).
    teeth : sequence of int
        Candidate teeth.

    Returns
    -------
    list of FaultScore
        Best first.
    """
    teeth = [int(t) for t in teeth]
    changes = [{"stiffness_loss": _PROBE_LOSS, "fault_tooth": float(t)} for t in teeth]
    signatures = _signatures(res, theta, changes)
    r = _project(res.residuals(theta)[:, None], jacobian)[:, 0]
    scores = []
    for tooth, s in zip(teeth, signatures, strict=True):
        s = s / _PROBE_LOSS
        sp = _project(s[:, None], jacobian)[:, 0]
        norm2 = float(sp @ sp)
        if norm2 == 0:
            scores.append(FaultScore(tooth, 0.0, 0.0, s))
            continue
        loss = -float(sp @ r) / norm2
        decrease = float(sp @ r) ** 2 / norm2 if loss > 0 else 0.0
        scores.append(FaultScore(tooth, decrease, loss, s))
    return sorted(scores, key=lambda sc: -sc.chi2_decrease)


def eccentricity_seeds(
    res: PeriodicResiduals, theta: np.ndarray, jacobian: np.ndarray, count: int = 2
) -> EccentricitySeeds:
    """Starts for (depth, phase) from three probes of the model (see the module notes)."""
    phases = np.radians(_PROBE_PHASES_DEG)
    d0 = _PROBE_DEPTH
    changes = [
        {"eccentricity_a": d0 * math.cos(ph), "eccentricity_b": d0 * math.sin(ph)} for ph in phases
    ]
    base_p = res.problem.model_parameters(theta)[0]
    for change in changes:  # keep a fault the problem already has
        change.setdefault("stiffness_loss", float(base_p[PARAMETER_INDEX["stiffness_loss"]]))
    y = np.array(_signatures(res, theta, changes))
    square = y.mean(axis=0)
    harmonic = (2.0 / 3.0) * np.tensordot(np.exp(-3j * phases), y, axes=1)
    r = _project(res.residuals(theta)[:, None], jacobian)[:, 0]
    u = _project(square[:, None], jacobian)[:, 0]
    hp = _project(np.column_stack([harmonic.real, harmonic.imag]), jacobian)
    depths = np.linspace(0.02, 0.9, 45)
    grid_phase = np.radians(np.arange(0.0, 120.0, 2.0))
    best = np.full(grid_phase.size, np.inf)
    best_depth = np.zeros(grid_phase.size)
    for i, ph in enumerate(grid_phase):
        c3 = hp[:, 0] * math.cos(3 * ph) - hp[:, 1] * math.sin(3 * ph)
        for depth in depths:
            m = (depth / d0) ** 2 * u + (depth / d0) ** 3 * c3
            cost = float(np.sum((r + m) ** 2))
            if cost < best[i]:
                best[i], best_depth[i] = cost, depth
    base = float(r @ r)
    order = np.argsort(best)
    chosen: list[int] = []
    for i in order:
        if all(abs(grid_phase[i] - grid_phase[j]) >= math.radians(30.0) for j in chosen):
            chosen.append(int(i))
        if len(chosen) == count:
            break
    return EccentricitySeeds(
        tuple((float(best_depth[i]), float(grid_phase[i])) for i in chosen),
        tuple(base - float(best[i]) for i in chosen),
        square / d0**2,
    )


def offset_seeds(
    res: PeriodicResiduals, theta: np.ndarray, jacobian: np.ndarray, count: int = 1
) -> EccentricitySeeds:
    """Starts for the sun offset's ``(size [um], phase [rad])`` from its linear signature.

    The scaled residual changes for ``eccentricity_offset_a`` and ``_b`` of
    ``_PROBE_OFFSET_UM`` each, with what the nuisance unknowns absorb projected out, are
    fitted to the healthy residual by linear least squares; the step is the first start,
    the others are that size turned by ``360/count`` degrees.
    """
    base_p = res.problem.model_parameters(theta)[0]
    loss = float(base_p[PARAMETER_INDEX["stiffness_loss"]])
    changes = [
        {"eccentricity_offset_a": _PROBE_OFFSET_UM, "stiffness_loss": loss},
        {"eccentricity_offset_b": _PROBE_OFFSET_UM, "stiffness_loss": loss},
    ]
    signatures = np.column_stack(_signatures(res, theta, changes)) / _PROBE_OFFSET_UM
    r = _project(res.residuals(theta)[:, None], jacobian)[:, 0]
    sp = _project(signatures, jacobian)
    step, *_ = np.linalg.lstsq(sp, -r, rcond=None)
    size = min(float(np.hypot(*step)), 400.0)
    size = max(size, _PROBE_OFFSET_UM / 10.0)
    phase = math.atan2(step[1], step[0])
    decrease = float(r @ r) - float(np.sum((r + sp @ step) ** 2))
    starts = tuple((size, phase + 2.0 * math.pi * j / count) for j in range(count))
    return EccentricitySeeds(starts, (decrease,) * count, None, signatures)


@dataclass(frozen=True)
class Start:
    """One start of a multistart.

    Attributes
    ----------
    label : str
        What it varies (for the report).
    residuals : object
        The problem's residuals object (``residuals``, ``jacobian``, ``problem``).
    theta : ndarray
        The start.
    meta : dict
        What the start varies, for a relay (e.g. ``{"turn_deg": 120.0}``).
    """

    label: str
    residuals: object
    theta: np.ndarray
    meta: dict = field(default_factory=dict)


def _run(res, theta0, settings, max_iterations, callback):
    settings = dataclasses.replace(settings, max_iterations=max(1, max_iterations))
    return fit_residuals(res, theta0, settings, callback)


def _continue(res, outcome, settings, callback):
    """Run an unfinished outcome on to convergence, adding up the counts."""
    remaining = settings.max_iterations - outcome.iterations
    final = _run(res, outcome.z, settings, remaining, callback)
    return dataclasses.replace(
        final,
        iterations=final.iterations + outcome.iterations,
        evaluations=final.evaluations + outcome.evaluations,
        jacobians=final.jacobians + outcome.jacobians,
        seconds=final.seconds + outcome.seconds,
        history=outcome.history + final.history,
    )


def multistart(
    starts: list,
    settings: GaussNewtonSettings,
    screening_iterations: int = 2,
    callback=None,
    relay=None,
):
    """Fit the first start to convergence, then screen the others against it.

    Parameters
    ----------
    starts : list of Start
        The first is the most likely (it is converged in any case).
    settings : GaussNewtonSettings
    screening_iterations : int
        Iterations of every other start before it is compared with the first's optimum.
    callback : callable, optional
        Passed to :func:`~.solve.gauss_newton`.
    relay : callable, optional
        ``relay(start, values) -> Start``: the start rebuilt from the first's converged
        physical values (keeping what the start varies, e.g. the eccentricity's turn), so
        that it is screened with everything else already fitted.

    Notes
    -----
    The starts of one candidate end in minima whose costs differ by far more than the noise
    (a fault beside an eccentricity turned by 120 degrees: chi-square 1400 or 2100 against
    650 at the truth, measured), but from independent starts a few iterations do not rank
    them: the main effects and the nuisance unknowns are still moving, and their cost hides
    the difference. Two Gauss-Newton iterations ranked a wrong start first by cost, and so
    did the cost its linearisation promised. Relayed from the first start's optimum, only the
    difference between the starts is left to fit, and the screened costs rank them.

    Returns
    -------
    index : int
        The winning start.
    outcome : SolverOutcome
        Its fit.
    residuals : object
        Its residuals object.
    tried : list of dict
        Label, cost reached and iterations of each start.
    iterations : int
        Linearisations of all starts together.
    """
    first = starts[0]
    outcome0 = _run(first.residuals, first.theta, settings, settings.max_iterations, callback)
    tried = [{"start": first.label, "cost": outcome0.cost, "iterations": outcome0.iterations}]
    total = outcome0.iterations
    best, outcome, res = 0, outcome0, first.residuals
    if len(starts) == 1:
        return best, outcome, res, tried, total
    values = first.residuals.problem.values(outcome0.z)
    for i, start in enumerate(starts[1:], start=1):
        if relay is not None:
            start = relay(start, values)
        screened = _run(start.residuals, start.theta, settings, screening_iterations, callback)
        total += screened.iterations
        tried.append(
            {"start": start.label, "cost": screened.cost, "iterations": screened.iterations}
        )
        if screened.cost >= outcome.cost:
            continue
        if not screened.converged:
            screened = _continue(start.residuals, screened, settings, callback)
            total += screened.iterations - tried[-1]["iterations"]
            tried[-1].update(cost=screened.cost, iterations=screened.iterations)
        if screened.converged and screened.cost < outcome.cost:
            best, outcome, res = i, screened, start.residuals
    return best, outcome, res, tried, total
