"""Simulation at encoder resolution with CVODES or IDAS, from the periodic steady state.

Every excitation of the set repeats over one excitation period P (a quarter carrier turn for
Table 1), and the equations are linear in the state with P-periodic coefficients:
``x' = A(phi) x + b(phi)``. The periodic orbit therefore needs a single integration over P
of the state together with its variational equation ``Phi' = A Phi`` (the monodromy matrix,
whose eigenvalues are the Floquet multipliers): ``x0 = (I - Phi(P))^-1 x_P``. The variational
equation is integrated as part of the ODE rather than through the integrator's forward
sensitivities, so it is exact to the integrator's tolerance (casadi issue #4383).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import numpy as np

from .compiled_cache import compiled_integrator
from .dynamics import PARAMETER_INDEX, PlanetaryModel
from .parameters import SimulationSettings
from .periodic_shooting import orbit_tolerance, shoot_forward

__all__ = [
    "PeriodicOrbit",
    "SimulationError",
    "Simulator",
    "Solution",
    "UnstableOrbitError",
]


class SimulationError(RuntimeError):
    """An integration that failed, with the carrier angle where it failed."""


class UnstableOrbitError(SimulationError):
    """The periodic orbit is unstable (a Floquet multiplier outside the unit circle)."""

    def __init__(self, message: str, multipliers: np.ndarray):
        super().__init__(message)
        self.multipliers = multipliers


@dataclass(frozen=True)
class PeriodicOrbit:
    """The periodic steady state over one excitation period.

    Attributes
    ----------
    initial_state : ndarray (2n,)
        Scaled state on the orbit at phi = 0.
    floquet_multipliers : ndarray of complex (2n,)
        Eigenvalues of the monodromy matrix, sorted by decreasing modulus.
    period : float
        Excitation period [rad of carrier].
    seconds : float
        Wall time of the shooting solve [s].
    method : {'monodromy', 'magnus', 'forward'}
        ``monodromy``: every multiplier from the monodromy matrix integrated with the
        state (CVODES); ``magnus``: the same from a Magnus integrator, for large models
        (:mod:`planetias.model.monodromy`), the orbit corrected by one integrated period;
        ``forward``: the orbit by
        forward shooting and, as the only "multiplier", the contraction ratio of its last two
        corrections (an estimate of the largest modulus, limited by the tolerances).
    """

    initial_state: np.ndarray
    floquet_multipliers: np.ndarray
    period: float
    seconds: float
    method: str = "monodromy"

    @property
    def max_multiplier(self) -> float:
        """Largest Floquet multiplier modulus [-]; below 1 for a stable orbit."""
        return float(np.max(np.abs(self.floquet_multipliers)))

    @property
    def stable(self) -> bool:
        """True unless a multiplier lies outside the unit circle.

        A multiplier on the circle (an undamped model, a rigid-body mode) is marginal and
        counts as stable; see :attr:`marginal`. The tolerance is 1e-4, not the integrator's
        1e-8: a rigid-body mode is a double multiplier at 1 with a single eigenvector, and
        an error eps in such a Jordan block moves the eigenvalues by sqrt(eps).
        """
        return self.max_multiplier <= 1.0 + _MARGINAL

    @property
    def marginal(self) -> bool:
        """True when the largest multiplier lies on the unit circle (to 1e-4)."""
        return abs(self.max_multiplier - 1.0) <= _MARGINAL


@dataclass(frozen=True)
class Solution:
    """A simulated record on the encoder's equal-angle grid.

    Attributes
    ----------
    carrier_angle : ndarray (m,)
        Nominal carrier angle of each sample [rad], ``2 pi k / PPR``.
    time : ndarray (m,)
        Time of each sample [s].
    dofs : tuple of str
        Coordinate names.
    displacement : ndarray (n, m)
        Vibration coordinates about the rigid rotation [rad or m].
    velocity : ndarray (n, m)
        Their time derivatives at the samples [rad/s or m/s].
    ias : ndarray (n, m)
        Angular speed of every body in the fixed frame [rad/s]: the mean over each nominal
        line interval ``(phi_(k-1), phi_k]``, i.e. the rigid speed plus
        ``(q_k - q_(k-1)) / (t_k - t_(k-1))`` (pins: tangential velocity [m/s]). Sampling
        ``velocity`` instead would alias the mesh modes, at 10-25 kHz far above the
        encoder's Nyquist order, onto the record. The carrier's encoder measures between
        line crossings instead: :attr:`carrier_ias`.
    sun_mesh_force, ring_mesh_force : ndarray (N, m)
        Mesh forces, compression positive [N].
    orbit : PeriodicOrbit or None
        The periodic orbit the record started from.
    parameters : ndarray
        The parameter vector simulated.
    timings : dict
        Wall times [s] of the steps.
    """

    carrier_angle: np.ndarray
    time: np.ndarray
    dofs: tuple[str, ...]
    displacement: np.ndarray
    velocity: np.ndarray
    ias: np.ndarray
    sun_mesh_force: np.ndarray
    ring_mesh_force: np.ndarray
    orbit: PeriodicOrbit | None
    parameters: np.ndarray
    timings: dict = field(default_factory=dict)

    def body(self, name: str) -> np.ndarray:
        """IAS of one body [rad/s], e.g. ``'carrier'``."""
        return self.ias[self.dofs.index(name)]

    @cached_property
    def carrier_ias(self) -> np.ndarray:
        """Carrier IAS [rad/s] as the carrier's encoder measures it (elapsed-time method).

        Sample k is the line angle ``2 pi / PPR`` over the time between the crossings of
        lines k-1 and k (:meth:`carrier_pulse_times`): the signal ``planetias record`` ->
        ``diagnose`` analyses, so every command sees one observation model. The mean over
        the nominal line interval (``ias`` of the carrier) is off by about 11 % of the
        fluctuation on the paper's faulty set (``estimation/observation.py``): the lines
        cross a few per cent of a line away from the nominal angles. One value per sample,
        like ``carrier_angle``. On a periodic orbit of whole samples a period, the crossings
        outside the samples (line 0's; the last one's when the carrier lags) are those one
        period inside them; otherwise they are extrapolated (:meth:`_line_zero_time`).
        """
        phi = self.carrier_angle
        step = phi[1] - phi[0]
        omega_c = phi[-1] / self.time[-1]
        times = self.carrier_pulse_times()
        whole = None if self.orbit is None else self.orbit.period / step
        if whole is not None and abs(whole - round(whole)) < 1e-9 and 2 <= whole < times.size:
            # on the orbit, a crossing outside the samples is one a period inside them
            whole, shift = round(whole), self.orbit.period / omega_c
            times = times.copy()
            times[-1] = times[-1 - whole] + shift  # after the last sample if the carrier lags
            times[0] = times[whole] - shift  # before the first if it leads
            first = times[whole - 1] - shift
        else:
            first = self._line_zero_time(step, omega_c)
        speed = step / np.diff(np.concatenate([[first], times]))
        speed.flags.writeable = False  # computed once and shared: nobody may edit it
        return speed

    def _line_zero_time(self, step: float, omega_c: float) -> float:
        """When the line at ``carrier_angle[0] - step`` (0) passes, off the orbit [s].

        From the first interval, whose start ``theta_c(0)`` the interval mean (``ias``)
        holds exactly and whose rate there is the parabola's through ``theta_c(0)``,
        ``theta_c(phi_1)`` and the rate at ``phi_1``: 4e-3 rad/s off (10 % of the
        fluctuation) on the paper's faulty set, in that one sample; the last sample's
        crossing is extrapolated likewise (:func:`_hermite`). On a periodic orbit of whole
        samples a period both ends are exact (:attr:`carrier_ias`).
        """
        c = self.dofs.index("carrier")
        start = self.carrier_angle[0] - step
        theta1, rate1 = self.displacement[c, 0], self.velocity[c, 0] / omega_c
        theta0 = theta1 - (self.ias[c, 0] - omega_c) * step / omega_c
        rate0 = 2.0 * (theta1 - theta0) / step - rate1
        nodes = np.array([start, self.carrier_angle[0]])
        values, rates = np.array([theta0, theta1]), np.array([rate0, rate1])
        crossing = np.array([start - theta0])
        for _ in range(3):
            theta_at, rate_at = _hermite(crossing, nodes, values, rates)
            crossing = crossing - (crossing + theta_at - start) / (1.0 + rate_at)
        return float(crossing[0] / omega_c)

    @property
    def carrier_ias_fluctuation(self) -> np.ndarray:
        """Carrier IAS with its mean removed [rad/s] (Fig. 9)."""
        w = self.carrier_ias
        return w - w.mean()

    def carrier_pulse_times(self) -> np.ndarray:
        """Ideal rising-edge times of the carrier encoder's lines [s].

        Line k passes when the carrier's actual angle ``phi + theta_c(phi)`` reaches
        ``2 pi k / PPR``; the samples are at the nominal angles ``phi_k = 2 pi k / PPR``, so
        the crossing is at ``phi_k - theta_c`` to first order, refined by Newton steps on the
        cubic Hermite interpolant of ``theta_c`` and its rate ``d theta_c / d phi`` (both
        known at every sample). The crossing sits a few per cent of a line from a sample and
        ``theta_c`` carries content up to the encoder's Nyquist order, so a linear
        interpolant there puts the IAS off by 5.8e-3 rad/s rms on the paper's faulty set
        (13 % of its fluctuation), the Hermite one by 2.0e-4 (0.5 %; measured against crossings
        on a 32 times finer grid). Time is ``phi / Omega_c``; the first sample's line is k = 1.
        """
        c = self.dofs.index("carrier")
        theta = self.displacement[c]
        phi = self.carrier_angle
        omega_c = phi[-1] / self.time[-1]
        rate = self.velocity[c] / omega_c  # d theta_c / d phi
        crossing = phi - theta
        for _ in range(2):
            theta_at, rate_at = _hermite(crossing, phi, theta, rate)
            crossing = crossing - (crossing + theta_at - phi) / (1.0 + rate_at)
        return crossing / omega_c

    def contact_loss(self) -> list[dict]:
        """Where a mesh force goes negative (loss of contact): mesh, planet, first angle."""
        events = []
        for mesh, forces in (
            ("sun_planet", self.sun_mesh_force),
            ("ring_planet", self.ring_mesh_force),
        ):
            for i, f in enumerate(forces):
                negative = np.flatnonzero(f < 0.0)
                if negative.size:
                    events.append(
                        {
                            "mesh": mesh,
                            "planet": i + 1,
                            "carrier_angle_rad": float(self.carrier_angle[negative[0]]),
                            "samples": int(negative.size),
                            "min_force_N": float(f.min()),
                        }
                    )
        return events


_MARGINAL = 1e-4
_MONODROMY_PIECES = 4
# from this many states on (the translational-torsional model: 36 for three planets) the
# monodromy comes from the Magnus integrator: CVODES on the (2n)^2 variational states took
# 14 s there, against 0.3 s (docs/performance.md); the torsional models (12-18 states) keep
# the CVODES monodromy
_MAGNUS_STATES = 30
_CVODES_OPTIONS = {"max_num_steps": 200000, "max_order": 5}
_IDAS_OPTIONS = {"max_num_steps": 200000}


def _integrator_options(settings: SimulationSettings, jit: bool = True) -> dict:
    opts = dict(_CVODES_OPTIONS if settings.integrator == "cvodes" else _IDAS_OPTIONS)
    opts.update({"reltol": settings.rtol, "abstol": settings.atol, "show_eval_warnings": False})
    if settings.jit and jit:
        opts.update(
            {
                "jit": True,
                "compiler": "shell",
                "jit_options": {"flags": ["-O2"], "verbose": False},
            }
        )
    return opts


class Simulator:
    """Integrators of one model, built once and reused.

    Parameters
    ----------
    model : PlanetaryModel
        The symbolic model.
    settings : SimulationSettings
        Integrator, tolerances, record length, output grid, JIT.
    """

    def __init__(self, model: PlanetaryModel, settings: SimulationSettings):
        self.model = model
        self.settings = settings
        self._cache: dict = {}
        self.build_seconds = 0.0

    # -- integrators -----------------------------------------------------------------------
    def _dae(self, variational: bool, shifted: bool = False) -> dict:
        s = self.model.symbols
        x, p, phi = s["x"], s["p"], s["phi"]
        ode = self.model.rhs_expression
        if shifted:  # the piece's start angle rides as an extra parameter
            offset = ca.SX.sym("offset")
            ode = ca.substitute(ode, phi, phi + offset)
            p = ca.vertcat(p, offset)
        if not variational:
            return {"t": phi, "x": x, "p": p, "ode": ode}
        n = x.shape[0]
        a = ca.jacobian(ode, x)
        big_phi = ca.SX.sym("Phi", n, n)
        d_phi = ca.mtimes(a, big_phi)
        return {
            "t": phi,
            "x": ca.vertcat(x, ca.vec(big_phi)),
            "p": p,
            "ode": ca.vertcat(ode, ca.vec(d_phi)),
        }

    def integrator(
        self,
        key: str,
        variational: bool,
        grid: np.ndarray,
        jit: bool = True,
        shifted: bool = False,
    ):
        """A CasADi integrator of the model over ``grid`` [rad of carrier angle], built once.

        Parameters
        ----------
        key : str
            Name of the integrator (with the grid, its cache key).
        variational : bool
            Integrate the variational equations beside the states (the monodromy).
        grid : ndarray
            Output angles from 0 [rad].
        jit : bool
            Allow the JIT (when the settings ask for it).
        shifted : bool
            Take the start angle as one more parameter (``p = [p; offset]``).
        """
        return self._integrator(key, variational, grid, jit=jit, shifted=shifted)

    def _integrator(
        self,
        key: str,
        variational: bool,
        grid: np.ndarray,
        jit: bool = True,
        shifted: bool = False,
    ):
        cache_key = (key, grid.size, float(grid[-1]))
        if cache_key not in self._cache:
            start = time.perf_counter()
            dae = self._dae(variational, shifted)
            opts = _integrator_options(self.settings, jit=jit)
            self._cache[cache_key] = compiled_integrator(
                key, self.settings.integrator, dae, 0.0, grid, opts
            )
            self.build_seconds += time.perf_counter() - start
        return self._cache[cache_key]

    def _call(self, integrator, x0, p, start_angle: float | None = None):
        if start_angle is not None:
            p = np.append(p, start_angle)
        try:
            return integrator(x0=x0, p=p)["xf"].full()
        except RuntimeError as exc:
            angle = _failure_angle(str(exc))
            where = f" near carrier angle {angle:.6g} rad" if angle is not None else ""
            raise SimulationError(
                f"{self.settings.integrator} failed{where} (tolerances rtol={self.settings.rtol},"
                f" atol={self.settings.atol}): loosen the tolerances, raise the damping, or "
                f"lower the number of Fourier harmonics; the integrator said: "
                f"{_first_line(str(exc))}"
            ) from None

    # -- periodic steady state -------------------------------------------------------------
    def floquet_multipliers(self, parameters: np.ndarray | None = None) -> PeriodicOrbit:
        """Periodic orbit from the monodromy matrix, with every Floquet multiplier.

        The state and its variational equation are integrated over the excitation period in
        :data:`_MONODROMY_PIECES` pieces, each from the identity, and the transition matrices
        are multiplied with their norm factored out, so a violently unstable orbit (the
        literal paper balance with stiff pins grows by e^1000 per period) gives its
        multiplier instead of an overflow. ``x0 = (I - Phi(P))^-1 x_P`` is exact for these
        linear equations whenever the orbit is not at a resonance (no multiplier at 1).
        """
        p = self._parameters(parameters)
        if self.model.n_states >= _MAGNUS_STATES:
            return self._magnus_orbit(p)
        period = self.model.excitation_period
        n = self.model.n_states
        start = time.perf_counter()
        pieces = _MONODROMY_PIECES
        integrator = self._integrator(
            "variational", True, np.array([period / pieces]), jit=False, shifted=True
        )
        identity = np.eye(n).ravel(order="F")
        x_p = np.zeros(n)
        product = np.eye(n)
        log_scale = 0.0
        for k in range(pieces):
            offset = k * period / pieces
            end = self._call(integrator, np.concatenate([x_p, identity]), p, offset)[:, -1]
            x_p = end[:n]
            piece = end[n:].reshape((n, n), order="F")
            product = piece @ product
            norm = float(np.max(np.abs(product)))
            scale_x = max(float(np.max(np.abs(x_p))), 1.0)
            if norm > 1e50 or scale_x > 1e50:
                product /= norm
                log_scale += math.log(norm)
                x_p = x_p / norm
        multipliers = _multipliers(product, log_scale)
        if log_scale > 0.0:
            orbit_x0 = np.full(n, np.nan)
        else:
            orbit_x0 = np.linalg.solve(np.eye(n) - product, x_p)
        return PeriodicOrbit(
            orbit_x0, multipliers, period, time.perf_counter() - start, method="monodromy"
        )

    def _magnus_orbit(self, p: np.ndarray) -> PeriodicOrbit:
        """Floquet multipliers by :func:`magnus_monodromy`, the orbit corrected once.

        The Magnus step resolves the excitation well enough for the multipliers (1e-4 of
        the largest or better) but leaves the periodic state ``(I - Phi)^-1 x_P`` off by
        0.3-1 % of its size. One period integrated from it by the record's own integrator gives the
        residual ``F(x0) - x0``, and for these linear equations the Newton step
        ``x0 += (I - Phi)^-1 (F(x0) - x0)`` removes it up to the monodromy's error times
        the residual (measured on Table 1's faulty set: the corrected orbit repeats under
        the integrated period map to 4.6e-8 of the state, 2e-6 on the paper scenario with
        JIT; tests/model/test_monodromy.py).
        """
        from .monodromy import magnus_monodromy

        period = self.model.excitation_period
        n = self.model.n_states
        start = time.perf_counter()
        product, forced, log_scale = magnus_monodromy(self.model, p)
        multipliers = _multipliers(product, log_scale)
        if log_scale > 0.0:
            orbit_x0 = np.full(n, np.nan)
        else:
            resolvent = np.eye(n) - product
            orbit_x0 = np.linalg.solve(resolvent, forced)
            integrator = self._integrator("period_end", False, np.array([period]))
            residual = self._call(integrator, orbit_x0, p)[:, -1] - orbit_x0
            orbit_x0 = orbit_x0 + np.linalg.solve(resolvent, residual)
        return PeriodicOrbit(
            orbit_x0, multipliers, period, time.perf_counter() - start, method="magnus"
        )

    def periodic_orbit(self, parameters: np.ndarray | None = None) -> PeriodicOrbit:
        """The periodic orbit, by forward shooting when it contracts fast, else by Newton.

        Starting from the static deflection, successive periods ``x_{k+1} = F_P(x_k)``
        converge at the rate of the largest Floquet multiplier (1e-4 per period for the
        paper's set). When the corrections stop shrinking fast, or after a few periods, the
        exact monodromy solve of :meth:`floquet_multipliers` takes over. The orbit is
        accepted when the correction is below ten times the tolerances, or when it has
        stopped shrinking below 1e-4 of the state (the period map's own integration error).
        The ratio of the smallest later correction to the first is kept as a contraction
        estimate; it is not a Floquet multiplier (use ``floquet=True`` for those).
        """
        p = self._parameters(parameters)
        period = self.model.excitation_period
        start = time.perf_counter()
        integrator = self._integrator("period_end", False, np.array([period]))
        outcome = shoot_forward(
            lambda x: (self._call(integrator, x, p)[:, -1], None),
            self.model.static_initial_state(p),
            orbit_tolerance(self.settings.rtol, self.settings.atol),
            min_periods=2,  # two corrections give the contraction estimate
        )
        if outcome.accepted:
            return PeriodicOrbit(
                outcome.end,
                np.array([outcome.contraction]),
                period,
                time.perf_counter() - start,
                method="forward",
            )
        return self.floquet_multipliers(p)

    def check_flutter(self, parameters: np.ndarray | None = None) -> None:
        """Refuse at once a model that grows by more than e^30 per period at mean stiffness.

        Integrating such a model over a period only to learn that it explodes takes long;
        the eigenvalues of the constant-stiffness system already say so.
        """
        from .modes import modal_analysis

        p = self._parameters(parameters)
        growth = modal_analysis(
            self.model, mesh_damping_ratio=float(p[PARAMETER_INDEX["mesh_damping_ratio"]])
        ).damped_growth_rate
        period_s = self.model.excitation_period / (
            float(p[PARAMETER_INDEX["input_speed"]]) / self.model.ratio
        )
        exponent = growth * period_s
        if exponent > 30.0:
            estimate = np.array([math.exp(min(exponent, 700.0))])
            raise UnstableOrbitError(
                f"the {self.model.balance.name} torque balance is unstable already at the mean "
                f"mesh stiffness: growth rate {growth:.4g} 1/s, |mu| ~ e^{exponent:.0f} per "
                "excitation period (flutter of the asymmetric equations); soften the planet "
                "pins (model.planet_pin_stiffness_N_per_m), raise the damping, or use the "
                "classical or pin_compliant balance",
                estimate,
            )

    def _parameters(self, parameters) -> np.ndarray:
        if parameters is None:
            return self.model.nominal_parameters
        p = np.asarray(parameters, dtype=float)
        if p.shape != self.model.nominal_parameters.shape:
            raise ValueError(
                f"parameters of shape {p.shape} do not match {self.model.nominal_parameters.shape}"
            )
        return p

    # -- records ---------------------------------------------------------------------------
    def output_grid(self, revolutions: float | None = None) -> np.ndarray:
        """Nominal carrier angles of the encoder samples [rad], ``2 pi k/PPR``, k = 1..K."""
        revs = self.settings.carrier_revolutions if revolutions is None else revolutions
        ppr = self.settings.samples_per_revolution
        count = round(revs * ppr)
        if count < 2:
            raise ValueError(f"a record of {revs=} at {ppr} samples/rev has fewer than 2 samples")
        return 2.0 * math.pi * np.arange(1, count + 1) / ppr

    def samples_per_period(self) -> int | None:
        """Encoder samples in one excitation period, when that is a whole number."""
        g = self.model.params.gearset
        ppr = self.settings.samples_per_revolution
        if (ppr * g.sun_teeth) % g.ring_teeth:
            return None
        return ppr * g.sun_teeth // g.ring_teeth

    def run(
        self,
        parameters: np.ndarray | None = None,
        revolutions: float | None = None,
        require_stable: bool = True,
        floquet: bool = True,
    ) -> Solution:
        """Simulate a record on the encoder grid, from the periodic orbit or the static state.

        On the periodic orbit every excitation period is the same, so when a period holds a
        whole number of encoder samples one period is integrated and repeated; otherwise the
        whole record is integrated from the orbit's initial state.

        Parameters
        ----------
        parameters : ndarray, optional
            Parameter vector (default: the scenario's).
        revolutions : float, optional
            Record length [carrier revolutions] (default: the settings').
        require_stable : bool
            Raise :class:`UnstableOrbitError` for an unstable orbit.
        floquet : bool
            Compute every Floquet multiplier (one more integration of the variational
            equations); otherwise only the forward-shooting contraction estimate.

        Raises
        ------
        UnstableOrbitError, SimulationError
        """
        model = self.model
        p = self._parameters(parameters)
        timings = {}
        orbit = None
        grid = self.output_grid(revolutions)
        if self.settings.steady_state == "periodic":
            if require_stable:
                self.check_flutter(p)
            orbit = self.floquet_multipliers(p) if floquet else self.periodic_orbit(p)
            timings["periodic_orbit_s"] = orbit.seconds
            if require_stable and not orbit.stable:
                raise UnstableOrbitError(
                    f"the periodic orbit of the {model.balance.name} torque balance is unstable: "
                    f"largest Floquet multiplier |mu| = {orbit.max_multiplier:.6g} > 1 "
                    "(flutter of the asymmetric equations or parametric resonance); raise the "
                    "damping, soften the planet pins (model.planet_pin_stiffness_N_per_m), "
                    "change the speed, or use the classical or pin_compliant balance",
                    orbit.floquet_multipliers,
                )
            start = time.perf_counter()
            per_period = self.samples_per_period()
            if per_period is not None:
                period_grid = grid[:per_period] if grid.size >= per_period else None
                if period_grid is None:
                    period_grid = (
                        2.0
                        * math.pi
                        * np.arange(1, per_period + 1)
                        / (self.settings.samples_per_revolution)
                    )
                one = self._call(
                    self._integrator("period", False, period_grid), orbit.initial_state, p
                )
                x = one[:, np.arange(grid.size) % per_period]
            else:
                x = self._call(self._integrator("record", False, grid), orbit.initial_state, p)
            x0 = orbit.initial_state
        else:
            start = time.perf_counter()
            x0 = model.static_initial_state(p)
            x = self._call(self._integrator("record", False, grid), x0, p)
        timings["integrate_s"] = time.perf_counter() - start
        timings["build_s"] = self.build_seconds
        return self._solution(grid, x0, x, p, orbit, timings)

    def _solution(self, grid, x0, x, p, orbit, timings) -> Solution:
        model = self.model
        speed = float(p[PARAMETER_INDEX["input_speed"]])
        q, qdot = model.unscale(x, speed)
        q0, _ = model.unscale(x0[:, None], speed)
        omega_c = speed / model.ratio
        # the mean speed over each line interval (phi_(k-1), phi_k], as an encoder measures
        # it; the sampled velocity aliases the mesh modes far above the encoder's Nyquist
        steps = np.diff(np.concatenate([[0.0], grid])) / omega_c
        ias = model.nominal_speeds(speed)[:, None] + np.diff(np.hstack([q0, q]), axis=1) / steps
        forces = model.mesh_forces.map(grid.size)(grid[None, :], x, p)
        sun_f, ring_f = (np.asarray(f.full()) for f in forces)
        return Solution(
            carrier_angle=grid,
            time=grid / omega_c,
            dofs=model.dofs,
            displacement=q,
            velocity=qdot,
            ias=ias,
            sun_mesh_force=sun_f,
            ring_mesh_force=ring_f,
            orbit=orbit,
            parameters=np.asarray(p, dtype=float),
            timings=timings,
        )


def _multipliers(product: np.ndarray, log_scale: float) -> np.ndarray:
    """Eigenvalues of a monodromy matrix whose norm ``e^log_scale`` was factored out,
    sorted by decreasing modulus (the modulus restored, capped at e^700)."""
    multipliers = np.linalg.eigvals(product)
    multipliers = multipliers[np.argsort(-np.abs(multipliers))]
    if log_scale > 0.0:
        magnitude = np.abs(multipliers) * math.exp(min(log_scale, 700.0))
        multipliers = multipliers / np.abs(multipliers) * magnitude
    return multipliers


def _hermite(x, xp, fp, dp):
    """Cubic Hermite interpolant of ``fp`` (slopes ``dp``) at ``x``, and its slope.

    Beyond the ends it extrapolates along the end sample's tangent: a line crossing near
    the record's last sample can fall after it (the carrier lags its nominal angle under
    load), and clamping there would put that pulse off by the lag.
    """
    x = np.asarray(x, dtype=float)
    k = np.clip(np.searchsorted(xp, x) - 1, 0, xp.size - 2)
    h = xp[k + 1] - xp[k]
    s = (x - xp[k]) / h
    s2, s3 = s * s, s * s * s
    h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
    value = h00 * fp[k] + h10 * h * dp[k] + h01 * fp[k + 1] + h11 * h * dp[k + 1]
    d00, d10, d01, d11 = 6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s
    slope = (d00 * fp[k] + d01 * fp[k + 1]) / h + d10 * dp[k] + d11 * dp[k + 1]
    for outside, end in ((x < xp[0], 0), (x > xp[-1], -1)):
        if outside.any():
            value[outside] = fp[end] + (x[outside] - xp[end]) * dp[end]
            slope[outside] = dp[end]
    return value, slope


def _first_line(text: str) -> str:
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else text


def _failure_angle(text: str) -> float | None:
    import re

    match = re.search(r"t = ([-+0-9.eE]+)", text)
    return float(match.group(1)) if match else None
