"""Periodic-steady-state fit: the record's period average against the model's periodic orbit.

Every excitation of the set repeats over the excitation period P (a quarter carrier turn,
625 encoder lines, for the paper's set), so on a stationary record the measured IAS of the
intervals ending at lines ``j, j + L, j + 2L, ...`` (L lines per period) scatter about one
periodic value. Fitting the model's periodic orbit to the L phase means, each weighted by its
count, is the same least-squares problem as fitting the whole record with the orbit repeated
(the within-phase scatter does not depend on the parameters), at the cost of one period of
integration per evaluation instead of the whole record.

The orbit is found by forward shooting from the last evaluation's orbit: the paper's set
contracts by a Floquet multiplier of about 1e-4 per period, so two periods reach the
integrator's own floor. When the corrections stop shrinking, the exact solve
``x0 = (I - Phi(P))^-1 x_P`` takes over (``x_P`` the state one period after zero, ``Phi(P)``
the monodromy matrix from the variational integrator; the equations are affine in the state).
The Jacobian is by forward differences of the prediction, integrated on threads, each
column over one period from the base orbit moved along the orbit's sensitivity found by the
previous Jacobian (over two periods the first time: the first period carries the transient
of the perturbed orbit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetias.model.dynamics import PARAMETER_INDEX
from planetias.model.periodic_shooting import (
    FORWARD_PERIODS,
    PREDICTION_FACTOR,
    orbit_tolerance,
    shoot_forward,
)
from planetias.model.simulation import SimulationError

from .integration import LineIntegrators
from .observation import EncoderObservation
from .problem import EstimationProblem

__all__ = ["PeriodicModel", "PeriodicResiduals", "lines_per_period"]

_FD_PERIODS = 2


@dataclass(frozen=True)
class _Orbit:
    start: np.ndarray  # scaled state at the grid's first point
    states: np.ndarray  # (2n, L + 1) over one period from start
    periods: int


class PeriodicModel:
    """The model's carrier IAS over one excitation period on its periodic orbit.

    Parameters
    ----------
    integrators : LineIntegrators
        Integrators of the model.
    observation : EncoderObservation
        The encoder's view of the model.
    lines : int
        Lines per excitation period L (a whole number: see
        :meth:`~planetias.model.simulation.Simulator.samples_per_period`).
    """

    def __init__(self, integrators: LineIntegrators, observation: EncoderObservation, lines):
        self.integrators = integrators
        self.observation = observation
        self.model = integrators.model
        self.lines = int(lines)
        self.evaluations = 0
        self.integrated_periods = 0

    def _exact_orbit(self, p: np.ndarray, offset: float) -> np.ndarray:
        n = self.model.n_states
        x_end, phi = self.integrators.run_variational(self.lines, np.zeros(n), p, offset)
        monodromy = phi[-1]
        multipliers = np.abs(np.linalg.eigvals(monodromy))
        if multipliers.max() >= 1.0:
            damping = p[PARAMETER_INDEX["mesh_damping_ratio"]]
            raise SimulationError(
                f"the periodic orbit is unstable at these parameters (largest Floquet "
                f"multiplier {multipliers.max():.4g}; damping ratio {damping:.4g})"
            )
        return np.linalg.solve(np.eye(n) - monodromy, x_end[:, -1])

    def orbit(self, p: np.ndarray, offset: float, warm: np.ndarray | None = None) -> _Orbit:
        """The periodic orbit over one period from the grid angle ``offset`` [rad]."""
        x = self.model.static_initial_state(p) if warm is None else np.array(warm, dtype=float)
        settings = self.integrators.simulator.settings

        def period_map(state):
            states = self.integrators.run(self.lines, state, p, offset)
            self.integrated_periods += 1
            return states[:, -1], states

        outcome = shoot_forward(
            period_map, x, orbit_tolerance(settings.rtol, settings.atol, PREDICTION_FACTOR)
        )
        if outcome.accepted:
            return _Orbit(outcome.start, outcome.payload, outcome.periods)
        start = self._exact_orbit(p, offset)
        states = self.integrators.run(self.lines, start, p, offset)
        self.integrated_periods += 2
        return _Orbit(start, states, FORWARD_PERIODS + 1)

    def carrier_rate_derivative(self, states: np.ndarray, p: np.ndarray, grid_offset: float):
        """``d x_v / d phi`` of the carrier's scaled velocity on the period's grid [-]."""
        angles = grid_offset + self.integrators.grid(self.lines)
        return self.observation.carrier_rate_derivative(states, p, angles)

    def phase_ias(
        self, states: np.ndarray, carrier_speed: float, p=None, grid_offset: float = 0.0
    ) -> np.ndarray:
        """IAS by phase: element j is the interval ending at a line ``= j (mod L)`` [rad/s].

        With the parameters ``p`` (and the grid's start angle) the line crossings carry their
        second-order term; without, the first order only.
        """
        rate = None if p is None else self.carrier_rate_derivative(states, p, grid_offset)
        ias = self.observation.ias(states, carrier_speed, rate)
        return np.concatenate([ias[-1:], ias[:-1]])

    def state_derivatives(self, states: np.ndarray, p: np.ndarray, encoder_offset: float):
        """``d x / d phi`` of the scaled states on the period's grid (the model's rhs)."""
        offset = self.observation.grid_offset(encoder_offset)
        angles = offset + self.integrators.grid(self.lines)
        rhs = self.model.rhs.map(angles.size)
        return np.asarray(rhs(angles[None, :], states, p).full())

    def phase_ias_change(self, states, change, p, encoder_offset: float) -> np.ndarray:
        """Change of :meth:`phase_ias` for a change ``change`` of the states on the grid."""
        angles = self.observation.grid_offset(encoder_offset) + self.integrators.grid(self.lines)
        g_end, g_start = self.observation.ias_state_gradients(states, p, angles)
        dy = np.sum(g_end * change[:, 1:], axis=0) + np.sum(g_start * change[:, :-1], axis=0)
        return np.concatenate([dy[-1:], dy[:-1]])

    def predict(self, p: np.ndarray, encoder_offset: float, warm=None):
        """``(ias_by_phase, orbit)`` for the model parameters ``p`` and the encoder offset."""
        self.evaluations += 1
        offset = self.observation.grid_offset(encoder_offset)
        orbit = self.orbit(p, offset, warm)
        return self.phase_ias(
            orbit.states, p[PARAMETER_INDEX["input_speed"]] / self.model.ratio, p, offset
        ), orbit

    def predict_from(self, ps: list, encoder_offsets: list, starts: list, periods: int):
        """IAS by phase at several parameter sets, each over ``periods`` from its start.

        Returns the IAS of the last period of each and the state it ended in.
        """
        count = len(ps)
        if count == 0:
            return [], []
        x = np.column_stack(starts)
        p_all = np.column_stack(ps)
        offsets = np.array([self.observation.grid_offset(o) for o in encoder_offsets])
        for _ in range(max(1, int(periods))):
            runs = self.integrators.run_many(self.lines, x, p_all, offsets)
            x = np.column_stack([r[:, -1] for r in runs])
        self.integrated_periods += max(1, int(periods)) * count
        ias = [
            self.phase_ias(r, p_all[4, k] / self.model.ratio, p_all[:, k], offsets[k])
            for k, r in enumerate(runs)
        ]
        return ias, [x[:, k] for k in range(count)]


class PeriodicResiduals:
    """Residuals and Jacobian of a periodic-mode problem, for :func:`.solve.gauss_newton`.

    Parameters
    ----------
    problem : EstimationProblem
        Unknowns and fixed values.
    periodic : PeriodicModel
        The periodic prediction.
    average : PeriodicAverage
        The record's period average.
    scale : float
        Noise rms of one interval [rad/s].
    floor : float
        Systematic error of the prediction itself, the same in every period [rad/s rms]
        (:meth:`~.identify.Identifier.numerical_floor`). Phase j's residual is
        ``(predicted - mean) / sqrt(scale^2 / count_j + floor^2)``: on a noise-free recording
        the floor, not the vanishing scatter, sets the units, and a fit that reaches it has
        converged.
    """

    def __init__(
        self,
        problem: EstimationProblem,
        periodic: PeriodicModel,
        average,
        scale,
        floor: float = 0.0,
    ):
        if average.lines != periodic.lines:
            raise ValueError(
                f"the average has {average.lines} phases, the model's period {periodic.lines}"
            )
        if not (math.isfinite(floor) and floor >= 0.0):
            raise ValueError(f"{floor=} rad/s must be a finite number >= 0")
        self.problem = problem
        self.periodic = periodic
        self.average = average
        self.residual_scale = float(scale)
        self.model_floor = float(floor)
        # each phase mean carries the noise of its count plus the prediction's own error,
        # which is the same in every period and does not average away
        variance = self.residual_scale**2 / average.counts + self.model_floor**2
        self.weights = 1.0 / np.sqrt(variance)
        self._cache: tuple | None = None
        self._warm: np.ndarray | None = None
        # d(orbit start)/d theta_i from the last Jacobian: warm starts for the next one
        self._sensitivity: tuple | None = None
        # rms noise of a prediction [rad/s]: the step pattern of the adaptive integrator
        # moves with the parameters; measured at the first Jacobian
        self.prediction_noise: float | None = None

    @property
    def n_samples(self) -> int:
        """Intervals of the record behind the average."""
        return self.average.n_samples

    @property
    def estimation_problem(self) -> EstimationProblem:
        """The parameters' problem (here the whole problem)."""
        return self.problem

    def _prediction(self, theta: np.ndarray):
        key = theta.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1], self._cache[2]
        p, encoder_offset, ias_offset = self.problem.model_parameters(theta)
        warm = self._warm
        if self._sensitivity is not None and warm is not None:
            at, start, z = self._sensitivity
            warm = start + z @ (theta - at)
        ias, orbit = self.periodic.predict(p, encoder_offset, warm)
        self._warm = orbit.start
        ias = ias + ias_offset
        self._cache = (key, ias, orbit)
        return ias, orbit

    def orbit_start(self, theta) -> np.ndarray:
        """Scaled state of the periodic orbit at the first grid point, at ``theta``."""
        return self._prediction(np.asarray(theta, dtype=float))[1].start

    def prediction(self, theta) -> np.ndarray:
        """Predicted IAS by phase [rad/s]."""
        return self._prediction(np.asarray(theta, dtype=float))[0]

    def residuals(self, theta) -> np.ndarray:
        """Weighted residuals ``sqrt(count) (predicted - mean) / scale`` by phase [-]."""
        ias, _ = self._prediction(np.asarray(theta, dtype=float))
        return self.weights * (ias - self.average.mean)

    def jacobian(self, theta, periods: int | None = None) -> np.ndarray:
        """d residuals / d theta by forward differences (L x k).

        Each column integrates the perturbed model from the base orbit moved by the last
        Jacobian's sensitivity of the orbit (one period; the transient left is second order
        in the parameter change since then), or over two periods when there is none or
        ``periods`` says so.
        """
        theta = np.asarray(theta, dtype=float)
        base, orbit = self._prediction(theta)
        steps = self.problem.steps()
        columns = np.zeros((base.size, theta.size))
        n = orbit.start.size
        known = None
        if self._sensitivity is not None and periods is None:
            known = self._sensitivity[2]
        count = (1 if known is not None else _FD_PERIODS) if periods is None else int(periods)
        ps, offsets, starts, which = [], [], [], []
        z = np.zeros((n, theta.size))
        p0, off0, _ = self.problem.model_parameters(theta)
        for i, name in enumerate(self.problem.names):
            scale = self.problem.unknowns[i].scale
            if name == "ias_offset":
                columns[:, i] = scale
                continue
            if name == "load_torque" and p0[PARAMETER_INDEX["load_torque"]] > 0:
                # the equations are homogeneous in (state, load): the orbit scales with it
                change = orbit.states * (scale / p0[PARAMETER_INDEX["load_torque"]])
                columns[:, i] = self.periodic.phase_ias_change(orbit.states, change, p0, off0)
                z[:, i] = orbit.start * (scale / p0[PARAMETER_INDEX["load_torque"]])
                continue
            if name == "encoder_offset":
                # the windows slide along the orbit: the states move with d x / d phi
                rate = self.periodic.state_derivatives(orbit.states, p0, off0) * scale
                columns[:, i] = self.periodic.phase_ias_change(orbit.states, rate, p0, off0)
                z[:, i] = rate[:, 0]
                continue
            shifted = theta.copy()
            shifted[i] += steps[i]
            p, encoder_offset, _ = self.problem.model_parameters(shifted)
            ps.append(p)
            offsets.append(encoder_offset)
            start = orbit.start if known is None else orbit.start + steps[i] * known[:, i]
            starts.append(start)
            which.append(i)
        if which:
            ias_offset = self.problem.model_parameters(theta)[2]
            if count == 1:
                perturbed, ends = self.periodic.predict_from(ps, offsets, starts, 1)
                reference = base
            else:  # the base too, over as many periods from the same start
                perturbed, ends = self.periodic.predict_from(
                    [p0, *ps], [off0, *offsets], [orbit.start, *starts], count
                )
                reference = perturbed[0] + ias_offset
                perturbed, ends = perturbed[1:], ends[1:]
                # the same orbit integrated over another stretch: what differs is noise
                self.prediction_noise = float(np.sqrt(np.mean((reference - base) ** 2)))
            for i, ias, end in zip(which, perturbed, ends, strict=True):
                columns[:, i] = (ias + ias_offset - reference) / steps[i]
                z[:, i] = (end - orbit.start) / steps[i]
        self._sensitivity = (theta.copy(), orbit.start.copy(), z)
        return self.weights[:, None] * columns

    def residual_spectrum(self, z=None) -> np.ndarray | None:
        """Noise spectrum of the residuals (residual units), from the period scatter."""
        spectrum = self.average.spectrum
        if spectrum is None:
            return None
        # the floor, the same in every period, counts whole in each phase mean: white in the
        # phase at ``periods floor^2`` on the scale of one interval's noise spectrum
        periods = float(np.mean(self.average.counts))
        floor = periods * self.model_floor**2
        return (spectrum + floor) / (self.residual_scale**2 + floor)

    def column_noise(self) -> np.ndarray:
        """Expected norm of the noise in each Jacobian column [residual units per theta].

        A forward difference divides the prediction noise of two integrations by the step;
        the load, encoder-offset and IAS-offset columns are analytic (no such noise).
        """
        noise = self.prediction_noise
        if noise is None:
            noise = 1e-7 * float(np.mean(self.average.mean))
        norm = float(np.linalg.norm(self.weights)) * noise
        analytic = {"load_torque", "encoder_offset", "ias_offset"}
        steps = self.problem.steps()
        return np.array(
            [
                1e-3 * norm if name in analytic else math.sqrt(2.0) * norm / steps[i]
                for i, name in enumerate(self.problem.names)
            ]
        )

    def noise_level(self) -> float | None:
        """RMS noise of one residual's evaluation [residual units], once measured.

        The prediction noise (the same orbit over another stretch, measured at the first
        Jacobian) times the rms weight; None before it is known.
        """
        if self.prediction_noise is None:
            return None
        return float(self.prediction_noise * np.sqrt(np.mean(self.weights**2)))

    def full_sum_of_squares(self, theta) -> float:
        """Sum of squared IAS residuals over the whole record [rad^2/s^2]."""
        ias, _ = self._prediction(np.asarray(theta, dtype=float))
        between = float(np.sum(self.average.counts * (ias - self.average.mean) ** 2))
        return float(self.average.within_sum_of_squares + between)

    def chi_square(self, theta) -> float:
        """``sum r^2`` of the weighted residuals (the fit's statistic) [-]."""
        r = self.residuals(theta)
        return float(r @ r)

    @property
    def statistic_samples(self) -> int:
        """Residuals behind :meth:`chi_square`: the L phases [-]."""
        return self.average.lines

    @property
    def warm_start(self) -> np.ndarray | None:
        """The last orbit's start state (to continue a related problem from)."""
        return self._warm

    def adopt_warm_start(self, state) -> None:
        """Start the next orbit search from ``state`` (e.g. a related problem's orbit)."""
        self._warm = None if state is None else np.asarray(state, dtype=float)
        self._cache = None
        self._sensitivity = None


def lines_per_period(model, ppr: int) -> int:
    """Encoder lines in one excitation period; ValueError when not a whole number."""
    g = model.params.gearset
    lines = ppr * g.sun_teeth / g.ring_teeth
    if abs(lines - round(lines)) > 1e-9:
        raise ValueError(
            f"one excitation period holds {lines:.6g} encoder lines (PPR {ppr} x Zs "
            f"{g.sun_teeth} / Zr {g.ring_teeth}), not a whole number: the periodic mode needs "
            "whole lines; use mode='multiple_shooting'"
        )
    return round(lines)
