"""Fixed-step Gauss-Legendre collocation on the encoder's lines, with exact sensitivities.

The scaled equations are linear with coefficients periodic in the carrier angle,
``x' = A(phi) x + b(phi)`` (:mod:`.affine_form`). On a fixed grid, ``S`` steps per encoder
line, ``s``-stage Gauss-Legendre collocation (order ``2 s``, A-stable) turns one step into an
affine map ``x_(t+1) = R_t x_t + r_t``, exactly: the stage equations are linear and are
solved, not iterated. Everything that follows is linear algebra:

* the periodic orbit is the fixed point of the period map, ``x_0 = (I - M)^-1 c`` with the
  monodromy ``M`` the product of the step maps (its eigenvalues the Floquet multipliers);
* its derivative with respect to any parameter is the same solve with the derivative of the
  step maps as a source, ``S_(t+1) = R_t S_t + w_t``, ``S_0 = (I - M)^-1 S_N``;
* the result is a smooth, deterministic function of the parameters: two evaluations 1e-9
  apart differ by what the sensitivity predicts, not by an adaptive integrator's noise.

The states are ``x = [x_q; x_v]`` with ``x_q' = alpha x_v`` (``alpha = omega_ref/Omega_c``):
only the velocity rows carry the stiffness, so the stage system reduces to the ``s n/2``
stage velocities, ``G Y_v = (1 (x) I) x_v + h (a (x) I) P (1 (x) x_q) + h (a (x) I) f`` with
``G = I - h (a (x) Q) - h^2 alpha (a (x) I) P (a (x) I)``, ``P`` the stiffness block of
``A`` at the stage nodes and ``Q`` its velocity block. With ``E = a (x) I``, ``G = E M``
and ``M = a^-1 (x) I - h (I (x) Q) - h^2 alpha P (a (x) I)``, whose block ``(l, j)`` is a
constant less ``h^2 alpha a_lj P_l`` (``P`` is block-diagonal, one block a stage): only ``M``
is solved, against ``E^-1`` of the right-hand side, and building it is one scaled copy of
the stages' ``P`` where ``G`` took a product of every block with every stage's ``P``.

Accuracy (tests/model/test_collocation.py, docs/performance.md section 3): on the paper's
faulty set at 2500 PPR, five stages at two steps a line put the carrier IAS 5e-8 rad/s rms
from a CVODES integration at rtol 1e-12 (the resolution is chosen by :func:`resolution`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .affine_form import ANGLE, AffineForm
from .affine_scan import affine_scan
from .dynamics import PARAMETER_INDEX
from .stacked_solve import over_blocks, solve_stack

__all__ = [
    "ANGLE",
    "GaussLegendre",
    "LineCollocation",
    "PeriodicSolution",
    "StepMaps",
]


@dataclass(frozen=True)
class GaussLegendre:
    """The ``s``-stage Gauss-Legendre collocation tableau on [0, 1].

    Attributes
    ----------
    stages : int
    a : ndarray (s, s)
        ``a_ij = int_0^{c_i} l_j``, the Lagrange polynomials of the nodes.
    b : ndarray (s,)
        Weights.
    c : ndarray (s,)
        Nodes.
    d : ndarray (s,)
        ``a^-T b``: the step's end from the stage values, ``x' = (-1)^s x + sum d_i Y_i``.
    """

    stages: int
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray

    @classmethod
    def of(cls, stages: int) -> GaussLegendre:
        """The tableau of ``stages`` (1 to 8) stages."""
        if isinstance(stages, bool) or int(stages) != stages or not 1 <= stages <= 8:
            raise ValueError(f"{stages=} must be an integer from 1 to 8")
        s = int(stages)
        x, w = np.polynomial.legendre.leggauss(s)
        c, b = 0.5 * (x + 1.0), 0.5 * w

        def lagrange(t):  # l_j(t) for every node j, in product form: (len(t), s)
            t = np.asarray(t)[:, None]
            out = np.ones((t.shape[0], s))
            for m in range(s):
                others = np.arange(s) != m
                out[:, others] *= (t - c[m]) / (c[others] - c[m])
            return out

        # a_ij = int_0^{c_i} l_j, by the same s-point rule on [0, c_i] (exact: degree s - 1)
        a = np.stack([ci * (b @ lagrange(ci * c)) for ci in c])
        return cls(s, a, b, c, np.linalg.solve(a.T, b))

    @property
    def a_inverse(self) -> np.ndarray:
        """``a^-1`` (s, s): the stage equations are solved through it (condition of ``a``:
        28 for five stages)."""
        return np.linalg.inv(self.a)

    @property
    def sign(self) -> float:
        """``R(infinity) = (-1)^s`` of the stability function [-]."""
        return -1.0 if self.stages % 2 else 1.0


@dataclass
class StepMaps:
    """The affine step maps of one grid at one parameter vector, and what built them.

    Attributes
    ----------
    p : ndarray
        Parameter vector.
    grid_offset : float
        Angle of the grid's first point [rad].
    r_step, c_step : ndarray (N, 2n, 2n), (N, 2n)
        Step maps ``x -> R x + r``.
    r_line, c_line : ndarray (L, 2n, 2n), (L, 2n)
        Line maps (``S`` steps each).
    cumulative, forced : ndarray (L + 1, 2n, 2n), (L + 1, 2n)
        ``x_l = cumulative[l] x_0 + forced[l]`` at the lines.
    """

    p: np.ndarray
    grid_offset: float
    r_step: np.ndarray
    c_step: np.ndarray
    r_line: np.ndarray
    c_line: np.ndarray
    cumulative: np.ndarray
    forced: np.ndarray
    # for the sensitivities
    parts: object
    excitations: object
    stiffness_block: np.ndarray  # (N, s, nq, nq)
    velocity_block: np.ndarray  # (nq, nq)
    alpha: float
    stage_matrix: np.ndarray  # (N, s nq, s nq): M of the stage equations' G = E M
    u_map: np.ndarray  # (N, s nq, nq): Y_v per x_v
    v_map: np.ndarray  # (N, s nq, nq): Y_v per x_q
    w_map: np.ndarray  # (N, s nq): Y_v of the forcing
    parts_derivative: object = None  # AffineParts with a parameter axis, when first needed

    @property
    def monodromy(self) -> np.ndarray:
        """``M``: the period map's matrix (the grid's whole span)."""
        return self.cumulative[-1]


@dataclass(frozen=True)
class PeriodicSolution:
    """The periodic orbit on the lines, with what its sensitivities need.

    Attributes
    ----------
    states : ndarray (2n, L + 1)
        Scaled states at the lines (the last equals the first).
    multipliers : ndarray
        Floquet multipliers, largest modulus first.
    maps : StepMaps
    step_states : ndarray (N, 2n)
        States at the start of every step.
    """

    states: np.ndarray
    multipliers: np.ndarray
    maps: StepMaps
    step_states: np.ndarray

    @property
    def stable(self) -> bool:
        """All multipliers inside the unit circle."""
        return bool(np.max(np.abs(self.multipliers)) < 1.0)


class LineCollocation:
    """Gauss-Legendre collocation of a model over a stretch of encoder lines.

    Parameters
    ----------
    model : PlanetaryModel
    ppr : int
        Lines per carrier revolution [-].
    lines : int
        Lines of the stretch L (an excitation period for the periodic orbit).
    substeps : int
        Steps per line S.
    stages : int
        Gauss-Legendre stages s.
    form : AffineForm, optional
        The model's affine form (built when not given; share it between grids).
    line_angle : float, optional
        Angle of one "line" of the grid [rad] (default ``2 pi / ppr``, the encoder's); a grid
        over a period that is not whole encoder lines uses its own
        (:mod:`.period_collocation`).
    """

    def __init__(
        self,
        model,
        ppr: int,
        lines: int,
        substeps: int = 2,
        stages: int = 5,
        form=None,
        line_angle: float | None = None,
    ):
        for name, value in (("ppr", ppr), ("lines", lines), ("substeps", substeps)):
            if isinstance(value, bool) or int(value) != value or value < 1:
                raise ValueError(f"{name}={value!r} must be a positive integer")
        self.model = model
        self.form = AffineForm(model) if form is None else form
        self.tableau = GaussLegendre.of(stages)
        self.ppr, self.lines, self.substeps = int(ppr), int(lines), int(substeps)
        self.line_angle = 2.0 * math.pi / self.ppr if line_angle is None else float(line_angle)
        if not (math.isfinite(self.line_angle) and self.line_angle > 0.0):
            raise ValueError(f"line_angle={line_angle!r} must be a positive angle [rad]")
        self.h = self.line_angle / self.substeps
        self.n = model.n_states
        self.nq = self.n // 2
        steps = self.lines * self.substeps
        self.node_angles = self.h * (np.arange(steps)[:, None] + self.tableau.c[None, :])
        self._check_structure(model.nominal_parameters)

    @property
    def steps(self) -> int:
        """Steps N of the stretch."""
        return self.lines * self.substeps

    def line_grid(self, grid_offset: float = 0.0) -> np.ndarray:
        """Angles of the L + 1 lines [rad]."""
        return grid_offset + self.line_angle * np.arange(self.lines + 1)

    def _check_structure(self, p) -> None:
        """The position rows must read ``x_q' = alpha x_v`` whatever the angle."""
        parts = self.form.parts(p)
        nq = self.nq
        top = parts.a0[:nq]
        alpha = top[0, nq]
        expected = np.hstack([np.zeros((nq, nq)), alpha * np.eye(nq)])
        if not (
            np.allclose(top, expected, rtol=0, atol=1e-12 * abs(alpha))
            and not np.any(parts.b_k[:, :nq])
            and not np.any(parts.b_k[:, nq:, nq:])
            and not np.any(parts.b0[:nq])
        ):
            raise ValueError(
                "the collocation needs x_q' = alpha x_v and a stiffness acting on positions "
                "only; this model's equations are of another form"
            )

    # -- the step maps -------------------------------------------------------------------
    def step_maps(self, p: np.ndarray, grid_offset: float = 0.0) -> StepMaps:
        """The affine step and line maps at parameters ``p``, the grid from ``grid_offset``."""
        p = np.asarray(p, dtype=float)
        tab, h, nq, s = self.tableau, self.h, self.nq, self.tableau.stages
        steps = self.steps
        angles = (grid_offset + self.node_angles).ravel()
        parts = self.form.parts(p)
        exc = self.form.excitations(angles, p)
        velocity, position = slice(nq, None), slice(None, nq)
        stiff = self.form.state_matrix(parts, exc, velocity, position).reshape(steps, s, nq, nq)
        force = self.form.forcing(parts, exc, velocity).reshape(steps, s, nq)
        alpha = float(parts.a0[0, nq])
        q_block = parts.a0[nq:, nq:]
        # G = E M with E = a (x) I (module notes): G Y_v = R is M Y_v = E^-1 R, and
        # E^-1 R = [a^-1 1 (x) I, h P_l, h f_l], 2 nq + 1 columns
        a_inv = tab.a_inverse
        constant = (np.kron(a_inv, np.eye(nq)) - h * np.kron(np.eye(s), q_block)).reshape(
            s, nq, s, nq
        )
        unit = np.kron((a_inv @ np.ones(s))[:, None], np.eye(nq)).reshape(s, nq, nq)
        weights = (h * h * alpha) * tab.a[:, None, :, None]  # (l, ., j, .)
        m = np.empty((steps, s, nq, s, nq))
        solved = np.empty((steps, s * nq, 2 * nq + 1))
        ends = np.stack([tab.b, tab.d])  # the stages' sums the step's end takes
        summed = np.empty((steps, 2, nq, 2 * nq + 1))

        def block(start: int, stop: int) -> None:  # built, solved and read in the cache
            count = stop - start
            mb = m[start:stop]
            np.multiply(weights, stiff[start:stop, :, :, None, :], out=mb)
            np.subtract(constant, mb, out=mb)
            columns = np.empty((count, s, nq, 2 * nq + 1))
            columns[..., :nq] = unit
            columns[..., nq:-1] = h * stiff[start:stop]
            columns[..., -1] = h * force[start:stop]
            z = np.linalg.solve(
                mb.reshape(count, s * nq, s * nq), columns.reshape(count, s * nq, -1)
            )
            solved[start:stop] = z
            summed[start:stop] = (ends @ z.reshape(count, s, -1)).reshape(count, 2, nq, -1)

        over_blocks(block, steps, order=s * nq)
        m = m.reshape(steps, s * nq, s * nq)
        u_map, v_map, w_map = solved[..., :nq], solved[..., nq:-1], solved[..., -1]
        r_step, c_step = self._assemble(summed, alpha)
        r_line, c_line = self._lines(r_step, c_step)
        cumulative, forced = self._accumulate(r_line, c_line)
        return StepMaps(
            p,
            float(grid_offset),
            r_step,
            c_step,
            r_line,
            c_line,
            cumulative,
            forced,
            parts,
            exc,
            stiff,
            q_block,
            alpha,
            m,
            u_map,
            v_map,
            w_map,
        )

    def _assemble(self, summed, alpha):
        """Step maps ``R, r`` from the stage velocities' sums ``sum_i b_i Y_v,i`` and
        ``sum_i d_i Y_v,i`` per ``x_v``, ``x_q`` and the forcing (N, 2, nq, 2 nq + 1)."""
        h, nq, tab = self.h, self.nq, self.tableau
        steps = summed.shape[0]
        b_sum, d_sum = summed[:, 0], summed[:, 1]
        r = np.empty((steps, 2 * nq, 2 * nq))
        r[:, :nq, :nq] = np.eye(nq) + h * alpha * b_sum[..., nq:-1]
        r[:, :nq, nq:] = h * alpha * b_sum[..., :nq]
        r[:, nq:, :nq] = d_sum[..., nq:-1]
        r[:, nq:, nq:] = tab.sign * np.eye(nq) + d_sum[..., :nq]
        c = np.concatenate([h * alpha * b_sum[..., -1], d_sum[..., -1]], axis=1)
        return r, c

    def _lines(self, r_step, c_step):
        """Line maps: the ``S`` step maps of every line composed."""
        sub = self.substeps
        r = r_step.reshape(self.lines, sub, self.n, self.n)
        c = c_step.reshape(self.lines, sub, self.n)
        r_line, c_line = r[:, 0].copy(), c[:, 0].copy()
        for j in range(1, sub):
            c_line = (r[:, j] @ c_line[..., None])[..., 0] + c[:, j]
            r_line = r[:, j] @ r_line
        return r_line, c_line

    def _accumulate(self, r_line, c_line):
        """``x_l = cumulative[l] x_0 + forced[l]`` for l = 0..L (:func:`affine_scan`)."""
        cumulative, forced = affine_scan(r_line, c_line[..., None])
        return cumulative, forced[..., 0]

    # -- states --------------------------------------------------------------------------
    def periodic(self, p: np.ndarray, grid_offset: float = 0.0) -> PeriodicSolution:
        """The periodic orbit over the stretch (which must be a whole excitation period)."""
        return self.periodic_from(self.step_maps(p, grid_offset))

    def periodic_from(self, maps: StepMaps) -> PeriodicSolution:
        """The periodic orbit of given step maps (:meth:`step_maps`)."""
        monodromy = maps.monodromy
        multipliers = np.linalg.eigvals(monodromy)
        multipliers = multipliers[np.argsort(-np.abs(multipliers))]
        start = np.linalg.solve(np.eye(self.n) - monodromy, maps.forced[-1])
        return self._solution(maps, start, multipliers)

    def from_state(self, maps: StepMaps, start: np.ndarray) -> PeriodicSolution:
        """The states over the stretch from ``start`` (the maps of :meth:`step_maps`)."""
        return self._solution(maps, np.asarray(start, dtype=float), np.array([np.nan]))

    def _solution(self, maps, start, multipliers) -> PeriodicSolution:
        states = maps.cumulative @ start + maps.forced
        sub = self.substeps
        r = maps.r_step.reshape(self.lines, sub, self.n, self.n)
        c = maps.c_step.reshape(self.lines, sub, self.n)
        step_states = np.empty((self.lines, sub, self.n))
        step_states[:, 0] = states[:-1]
        for j in range(1, sub):
            step_states[:, j] = (r[:, j - 1] @ step_states[:, j - 1, :, None])[..., 0]
            step_states[:, j] += c[:, j - 1]
        return PeriodicSolution(states.T, multipliers, maps, step_states.reshape(-1, self.n))

    # -- sensitivities -------------------------------------------------------------------
    def stage_values(self, solution: PeriodicSolution):
        """Stage positions and velocities of every step on the solution: (N, s, nq) each."""
        maps = solution.maps
        tab, h, nq, s = self.tableau, self.h, self.nq, self.tableau.stages
        x = solution.step_states
        yv = (maps.u_map @ x[:, nq:, None] + maps.v_map @ x[:, :nq, None])[..., 0]
        yv = (yv + maps.w_map).reshape(-1, s, nq)
        yq = x[:, None, :nq] + (h * maps.alpha) * (tab.a @ yv)
        return yq, yv

    def step_sources(self, solution: PeriodicSolution, directions) -> np.ndarray:
        """``w_t = dR_t/dd x_t + dr_t/dd`` of every step for each direction: (N, 2n, D).

        ``directions`` holds parameter names (:data:`~.dynamics.PARAMETER_NAMES`),
        :data:`~.affine_form.ANGLE` and :class:`~.affine_form.StiffnessDirection` objects.
        """
        return self.stage_changes(solution, directions)[0]

    def stage_changes(self, solution: PeriodicSolution, directions) -> tuple:
        """The steps' sources (:meth:`step_sources`), the stage velocities' change at fixed
        step states (N, s, nq, D), the stage velocities (N, s, nq) and ``d alpha`` (D,)."""
        maps = solution.maps
        tab, h, nq, s = self.tableau, self.h, self.nq, self.tableau.stages
        steps = self.steps
        yq, yv = self.stage_values(solution)
        stages = np.concatenate([yq.reshape(-1, nq), yv.reshape(-1, nq)], axis=1)
        products = self.form.mesh_products(maps.parts, stages, slice(nq, None))
        dz = np.stack(
            [self._stage_change(maps, stages, yv, d, products) for d in directions], axis=-1
        )
        count = dz.shape[-1]
        # G dY_v = h E dz, so M dY_v = h dz (the step maps' notes)
        dyv = solve_stack(maps.stage_matrix, h * dz.reshape(steps, s * nq, count))
        dyv = dyv.reshape(steps, s, nq, count)
        d_alpha = np.array([self._alpha_change(maps, d) for d in directions])
        sources = np.empty((steps, self.n, len(directions)))
        ends = (np.stack([tab.b, tab.d]) @ dyv.reshape(steps, s, nq * count)).reshape(
            steps, 2, nq, count
        )
        sources[:, :nq] = (h * maps.alpha) * ends[:, 0]
        sources[:, :nq] += h * (tab.b @ yv)[..., None] * d_alpha
        sources[:, nq:] = ends[:, 1]
        return sources, dyv, yv, d_alpha

    def _parts_derivative(self, maps: StepMaps):
        if maps.parts_derivative is None:
            maps.parts_derivative = self.form.parts_derivative(maps.p)
        return maps.parts_derivative

    def _alpha_change(self, maps, direction) -> float:
        if not isinstance(direction, str) or direction == ANGLE:
            return 0.0
        j = PARAMETER_INDEX[direction]
        return float(self._parts_derivative(maps).a0[0, self.nq, j])

    def _stage_change(self, maps, stages, yv, direction, products) -> np.ndarray:
        """The change of the stage velocities' derivatives at fixed stage values: (N, s, nq)."""
        nq, steps, s = self.nq, self.steps, self.tableau.stages
        d_parts = None
        if isinstance(direction, str) and direction != ANGLE:
            d_parts = self._parts_derivative(maps)
        angles = (maps.grid_offset + self.node_angles).ravel()
        change = self.form.change(
            direction,
            maps.parts,
            d_parts,
            maps.excitations,
            angles,
            stages,
            slice(nq, None),
            products,
        ).reshape(steps, s, nq)
        d_alpha = self._alpha_change(maps, direction)
        if d_alpha:
            # the positions' stage values move with alpha: Y_q = x_q + h alpha (a Y_v)
            moved = self.h * (self.tableau.a @ yv)
            change += d_alpha * (maps.stiffness_block @ moved[..., None])[..., 0]
        return change

    def sensitivities(self, solution: PeriodicSolution, directions, periodic: bool = True):
        """Derivatives of the states at the lines for each direction: (D, 2n, L + 1).

        ``periodic``: of the periodic orbit (its start moves with the parameters); else of the
        states from a fixed start.
        """
        return self.sensitivities_from(solution, self.step_sources(solution, directions), periodic)

    def sensitivities_from(self, solution: PeriodicSolution, sources, periodic: bool = True):
        """:meth:`sensitivities` from the steps' sources (N, 2n, D) of :meth:`step_sources`."""
        maps = solution.maps
        sub = self.substeps
        r = maps.r_step.reshape(self.lines, sub, self.n, self.n)
        w = sources.reshape(self.lines, sub, self.n, -1)
        line_sources = w[:, 0]
        for j in range(1, sub):
            line_sources = r[:, j] @ line_sources + w[:, j]
        _, s0 = affine_scan(maps.r_line, line_sources, maps.cumulative)
        if periodic:
            start = np.linalg.solve(np.eye(self.n) - maps.monodromy, s0[-1])
            s0 = s0 + maps.cumulative @ start
        return np.transpose(s0, (2, 1, 0))
