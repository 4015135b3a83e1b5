"""Collocation over an excitation period that is not a whole number of encoder lines.

A planet tooth's fault repeats every ``Z_p`` mesh cycles, 922.62 lines at 2500 PPR on the
paper's set: the lines come back to the same place in it only after 21 periods (19,375
lines). A grid on the lines (:class:`.collocation.LineCollocation`) then spans 21 periods of
one orbit, 21 times the work. Here the grid spans one period ``P`` in ``M`` steps of
``h = P / M`` and the states at any angle of it, the lines each at its own place, come from
the collocation polynomial of the step that holds the angle (``theta`` its fraction of the
step, ``l_j`` the Lagrange polynomials of the nodes ``c_j``, ``L_j(theta) = int_0^theta l_j``):

``x_q(theta) = x_q,t + h alpha sum_j L_j(theta) Y_v,j`` (the positions' rows ``x_q' = alpha
x_v`` at the nodes), ``x_v(theta)`` the polynomial of degree ``s`` through ``(0, x_v,t)`` and
``(c_j, Y_v,j)``.

That is the collocation's own continuous solution, of order ``s + 1`` between the nodes (not
the ``2 s`` of the steps' ends), so the grid is finer than the line grid for the same error
(:func:`period_steps`). The sensitivities are the same combinations of the step states' and
stage velocities' sensitivities, exact as the grid's are.
"""

from __future__ import annotations

import math

import numpy as np

from .collocation import LineCollocation, PeriodicSolution

__all__ = ["PeriodCollocation", "dense_weights"]


def dense_weights(c: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weights of the collocation polynomial at step fractions ``theta`` (m,).

    Returns
    -------
    integrated : ndarray (m, s)
        ``L_j(theta) = int_0^theta l_j`` (the positions' weights of ``h alpha Y_v,j``).
    through : ndarray (m, s + 1)
        The Lagrange weights of the points ``0, c_1 .. c_s`` (the velocities' polynomial).
    """
    c = np.asarray(c, dtype=float)
    theta = np.asarray(theta, dtype=float)
    s = c.size
    integrated = np.empty((theta.size, s))
    for j in range(s):
        others = np.delete(c, j)
        poly = np.polynomial.Polynomial([1.0])
        for root in others:
            poly = poly * np.polynomial.Polynomial([-root, 1.0]) / (c[j] - root)
        integrated[:, j] = poly.integ()(theta)
    points = np.concatenate([[0.0], c])
    through = np.ones((theta.size, s + 1))
    for j in range(s + 1):
        for m in range(s + 1):
            if m != j:
                through[:, j] *= (theta - points[m]) / (points[j] - points[m])
    return integrated, through


class PeriodCollocation:
    """The periodic orbit over one period ``P`` on ``M`` steps, read at given angles.

    Parameters
    ----------
    model : PlanetaryModel
    period : float
        The excitation period P [rad of the carrier].
    steps : int
        Steps M over it.
    angles : ndarray (m,)
        Where the states are read, relative to the grid's start [rad] (any real angle:
        taken modulo P).
    stages : int
        Gauss-Legendre stages s.
    form : AffineForm, optional
    """

    def __init__(self, model, period: float, steps: int, angles, stages: int = 5, form=None):
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f"period={period!r} must be a positive angle [rad]")
        if isinstance(steps, bool) or int(steps) != steps or steps < 1:
            raise ValueError(f"steps={steps!r} must be a positive integer")
        self.period = float(period)
        self.grid = LineCollocation(
            model, 1, steps, 1, stages, form=form, line_angle=self.period / steps
        )
        self.form = self.grid.form
        self.n, self.nq = self.grid.n, self.grid.nq
        where = np.mod(np.asarray(angles, dtype=float), self.period) / self.grid.h
        step = np.minimum(np.floor(where).astype(int), self.grid.steps - 1)
        self.step = step
        self.integrated, self.through = dense_weights(self.grid.tableau.c, where - step)

    @property
    def steps(self) -> int:
        """Steps M of the period."""
        return self.grid.steps

    def periodic(self, p: np.ndarray, grid_offset: float = 0.0) -> PeriodicSolution:
        """The periodic orbit on the period's grid (starting at ``grid_offset`` [rad])."""
        return self.grid.periodic(p, grid_offset)

    def _read(self, x, yv, alpha: float, extra_q=None) -> np.ndarray:
        """States at the read angles from step states (N, 2n, ...) and stage velocities
        (N, s, nq, ...): (m, 2n, ...)."""
        nq, t = self.nq, self.step
        h_alpha = self.grid.h * alpha
        at_x, at_y = x[t], yv[t]  # (m, 2n, ...), (m, s, nq, ...)
        tail = (slice(None),) + (None,) * (at_x.ndim - 2)
        q = at_x[:, :nq] + h_alpha * np.einsum("ms,msq...->mq...", self.integrated, at_y)
        if extra_q is not None:
            q = q + extra_q
        v = self.through[:, :1][tail] * at_x[:, nq:]
        v = v + np.einsum("ms,msq...->mq...", self.through[:, 1:], at_y)
        return np.concatenate([q, v], axis=1)

    def states(self, solution: PeriodicSolution) -> np.ndarray:
        """The orbit's states at the read angles: (2n, m)."""
        _, yv = self.grid.stage_values(solution)
        return self._read(solution.step_states, yv, solution.maps.alpha).T

    def sensitivities(self, solution: PeriodicSolution, directions) -> np.ndarray:
        """The orbit's derivative at the read angles along each direction: (D, 2n, m)."""
        grid, maps, nq = self.grid, solution.maps, self.nq
        sources, explicit, yv, d_alpha = grid.stage_changes(solution, directions)
        at_steps = grid.sensitivities_from(solution, sources)[:, :, :-1]  # (D, 2n, N)
        dx = np.transpose(at_steps, (2, 1, 0))  # (N, 2n, D)
        # the stage velocities' total change: through the step's start, and explicitly
        through_x = maps.u_map @ dx[:, nq:] + maps.v_map @ dx[:, :nq]  # (N, s nq, D)
        dyv = through_x.reshape(explicit.shape) + explicit
        # positions also move with alpha itself: h d_alpha sum_j L_j Y_v,j
        moved = grid.h * np.einsum("ms,msq->mq", self.integrated, yv[self.step])
        out = self._read(dx, dyv, maps.alpha, moved[:, :, None] * d_alpha[None, None, :])
        return np.transpose(out, (2, 1, 0))
