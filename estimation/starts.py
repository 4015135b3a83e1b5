"""Starts for the fits, from the recording: the fault's tooth and the eccentricity's phase.

The fault tooth is discrete: ``fault_tooth`` is real-valued in the model, but between two
teeth it does not move a physical fault (the stiffness drop slides against the pair's own
engagement), so each fit fixes it at an integer and the teeth are scored first. A tooth's
*signature* is the exact derivative of the predicted IAS with respect to its loss (one
sensitivity of the orbit per tooth, all teeth in one solve); with what the nuisance unknowns
can absorb projected out, its correlation with a fit's residual says how much of the residual a
fault there would explain, and the linear estimate of its loss.

The eccentricity's phase is continuous, and with N identical, equally spaced planets the
carrier IAS depends on Eq. 14's modulation through ``depth^2`` (independent of the phase) and
``depth^N`` times a harmonic of order N in the phase (the lower orders cancel over the
planets). Three predictions at one depth and the phases ``0, 120/N, 240/N`` degrees separate
the two, and a grid over depth and phase against the residual gives the start
(:func:`eccentricity_seeds`; general in N, and for carriers that tell every phase apart, the
first harmonic). The sun offset's transmission error acts at first order: its two exact
signatures and one linear least-squares step give the start (:func:`offset_seeds`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetias.model.affine_form import StiffnessDirection
from planetias.model.dynamics import PARAMETER_INDEX

__all__ = [
    "EccentricitySeeds",
    "ToothScore",
    "eccentricity_seeds",
    "offset_seeds",
    "project_out",
    "tooth_scores",
]

_PROBE_DEPTH = 0.5


@dataclass(frozen=True)
class ToothScore:
    """What a fault on one tooth would explain of a fit's residual.

    Attributes
    ----------
    tooth : int
    chi2_decrease : float
        Linearised decrease of chi-square with the loss at its best value [-].
    loss : float
        That best loss [-] (negative: the tooth is no candidate).
    signature : ndarray
        Weighted residual change per unit loss.
    """

    tooth: int
    chi2_decrease: float
    loss: float
    signature: np.ndarray


@dataclass(frozen=True)
class EccentricitySeeds:
    """Starts for the eccentricity, best first, and the signatures they came from.

    Attributes
    ----------
    starts : tuple of (size, phase_rad)
        Size in the mechanism's unit (Eq. 14's depth [-] or the offset [m]).
    chi2_decrease : tuple of float
    square_signature : ndarray or None
        Weighted residual change per unit depth squared (Eq. 14's modulation).
    linear_signatures : ndarray (m, 2) or None
        Weighted residual change per metre of the offset's two components.
    """

    starts: tuple
    chi2_decrease: tuple
    square_signature: np.ndarray | None
    linear_signatures: np.ndarray | None = None


def project_out(vectors: np.ndarray, basis: np.ndarray | None) -> np.ndarray:
    """``vectors`` with their component in the column space of ``basis`` removed."""
    if basis is None or basis.size == 0:
        return vectors
    q, _ = np.linalg.qr(basis)
    return vectors - q @ (q.T @ vectors)


def tooth_scores(
    res, theta, jacobian, teeth, gear: str = "sun", planet: int = 0, residual=None
) -> list[ToothScore]:
    """Score a fault on each of ``teeth`` of ``gear`` (``sun``, ``ring``, or ``planet``:
    planet number ``planet``'s teeth) against the residual of the fit ``res`` at ``theta``.

    The signatures are exact derivatives at the fit's parameters (its own loss, usually zero,
    and eccentricity); ``jacobian`` is the fit's, whose columns are projected out, and
    ``residual`` its weighted residual where already had (default ``res.residuals(theta)``).
    """
    p, encoder_offset, _ = res.problem.model_parameters(theta)
    excitation = res.prediction.model.excitation
    if gear == "sun":
        names = ("stiffness_loss", "eccentricity_a", "eccentricity_b")
        loss, a, b = (float(p[PARAMETER_INDEX[n]]) for n in names)

        def change(t):
            return lambda phi: excitation.model_values(phi, loss, a, b, float(t)).d_loss

    elif gear == "ring":

        def change(t):
            q = p.copy()
            q[PARAMETER_INDEX["ring_fault_tooth"]] = float(t)
            return lambda phi: excitation.model_values_of(phi, q).d_ring_loss

    elif gear == "planet":

        def change(t):
            q = p.copy()
            q[PARAMETER_INDEX["planet_fault_tooth"]] = float(t)
            q[PARAMETER_INDEX["planet_fault_planet"]] = float(planet)
            return lambda phi: excitation.model_values_of(phi, q).d_planet_loss

    else:
        raise ValueError(f"{gear=} is not 'sun', 'ring' or 'planet'")
    directions = [StiffnessDirection(f"{gear} loss at tooth {t}", change(t)) for t in teeth]
    _, derivative = res.prediction.jacobian(p, encoder_offset, directions)
    signatures = res.weights[:, None] * derivative
    residual = res.residuals(theta) if residual is None else residual
    r = project_out(np.asarray(residual)[:, None], jacobian)[:, 0]
    projected = project_out(signatures, jacobian)
    scores = []
    for i, tooth in enumerate(teeth):
        sp = projected[:, i]
        norm2 = float(sp @ sp)
        if norm2 == 0.0:
            scores.append(ToothScore(int(tooth), 0.0, 0.0, signatures[:, i]))
            continue
        best = -float(sp @ r) / norm2
        decrease = float(sp @ r) ** 2 / norm2 if best > 0 else 0.0
        scores.append(ToothScore(int(tooth), decrease, best, signatures[:, i]))
    return sorted(scores, key=lambda sc: -sc.chi2_decrease)


def _probe(res, theta, changes: list[dict]) -> np.ndarray:
    """Weighted residual changes (m, len(changes)) for changes of the model parameters."""
    p0, offset, _ = res.problem.model_parameters(theta)
    base = res.prediction.ias(p0, offset)
    index = PARAMETER_INDEX
    out = []
    for change in changes:
        p = p0.copy()
        for name, value in change.items():
            p[index[name]] = value
        out.append(res.weights * (res.prediction.ias(p, offset) - base))
    # a probe without a meaningful orbit (Eq. 14's depth making a stiffness vanish) says
    # nothing: zero, so that the seed grid cannot pick it
    return np.nan_to_num(np.column_stack(out), nan=0.0, posinf=0.0, neginf=0.0)


def eccentricity_seeds(res, theta, jacobian, planets: int, phase_period: float, count=1):
    """Starts for Eq. 14's (depth, phase) from three probes (see the module notes).

    Parameters
    ----------
    res, theta, jacobian
        A fit without eccentricity, its optimum and Jacobian there.
    planets : int
        N: the order of the phase harmonic that survives on a symmetric carrier.
    phase_period : float
        The phase's period [rad]: ``2 pi / N`` on a symmetric carrier, else ``2 pi``.
    count : int
        Starts wanted, at least 30 % of the period apart.
    """
    order = max(1, round(2.0 * math.pi / phase_period))
    power = planets if order == planets else 1
    phases = np.arange(3) * (2.0 * math.pi / (3.0 * order))
    d0 = _PROBE_DEPTH
    changes = [
        {"eccentricity_a": d0 * math.cos(ph), "eccentricity_b": d0 * math.sin(ph)} for ph in phases
    ]
    y = _probe(res, theta, changes)
    square = y.mean(axis=1)
    harmonic = (2.0 / 3.0) * (y @ np.exp(-1j * order * phases))
    r = project_out(res.residuals(theta)[:, None], jacobian)[:, 0]
    u = project_out(square[:, None], jacobian)[:, 0]
    h = project_out(np.column_stack([harmonic.real, harmonic.imag]), jacobian)
    depths = np.linspace(0.02, d0, 25)  # within the probes' depth: no extrapolation
    grid = np.linspace(0.0, phase_period, 72, endpoint=False)
    costs = np.empty((grid.size, depths.size))
    for i, ph in enumerate(grid):
        along = h[:, 0] * math.cos(order * ph) + h[:, 1] * math.sin(order * ph)
        model = (depths / d0) ** 2 * u[:, None] + (depths / d0) ** power * along[:, None]
        costs[i] = np.sum((r[:, None] + model) ** 2, axis=0)
    best_depth = depths[np.argmin(costs, axis=1)]
    best_cost = costs.min(axis=1)
    chosen: list[int] = []
    for i in np.argsort(best_cost):
        apart = [
            abs((grid[i] - grid[j] + 0.5 * phase_period) % phase_period - 0.5 * phase_period)
            for j in chosen
        ]
        if all(d >= 0.3 * phase_period for d in apart):
            chosen.append(int(i))
        if len(chosen) == count:
            break
    base = float(r @ r)
    # the grid's shallowest depth best: the probes see no eccentricity, and the fit starts
    # at zero depth, a stationary point of Eq. 14's pair (the signature is of second order)
    sizes = [0.0 if best_depth[i] == depths[0] else float(best_depth[i]) for i in chosen]
    return EccentricitySeeds(
        tuple((size, float(grid[i])) for size, i in zip(sizes, chosen, strict=True)),
        tuple(base - float(best_cost[i]) for i in chosen),
        square / d0**2,
    )


def offset_seeds(res, theta, jacobian, count: int = 1) -> EccentricitySeeds:
    """Starts for the sun offset's ``(size [m], phase [rad])`` from its exact linear signature."""
    p, encoder_offset, _ = res.problem.model_parameters(theta)
    names = ["eccentricity_offset_a", "eccentricity_offset_b"]
    _, derivative = res.prediction.jacobian(p, encoder_offset, names)
    signatures = res.weights[:, None] * derivative
    r = project_out(res.residuals(theta)[:, None], jacobian)[:, 0]
    sp = project_out(signatures, jacobian)
    step, *_ = np.linalg.lstsq(sp, -r, rcond=None)
    size = float(np.clip(np.hypot(*step), 1e-6, 400e-6))
    phase = math.atan2(step[1], step[0])
    decrease = float(r @ r) - float(np.sum((r + sp @ step) ** 2))
    starts = tuple((size, phase + 2.0 * math.pi * j / count) for j in range(count))
    return EccentricitySeeds(starts, (decrease,) * count, None, signatures)
