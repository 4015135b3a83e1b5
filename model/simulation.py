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

import casadi as ca
import numpy as np

from ..infrastructure.compiled_cache import cached_integrator
from .dynamics import PARAMETER_INDEX, PlanetaryModel
from .parameters import SimulationSettings
from .periodic_shooting import orbit_tolerance, shoot_forward
from .solution import PeriodicOrbit, Solution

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


_MONODROMY_PIECES = 4


def _period_grid(model, period: float) -> np.ndarray:
    """Output angles of one period's integration [rad]: its end, with a stop at every sun
    period on the way when the period is longer (a planet's or ring's fault, 1 to 31 carrier
    turns for Table 1), so that CVODES's step limit applies to a quarter turn at a time."""
    pieces = max(1, math.ceil(period / model.params.gearset.excitation_period - 1e-9))
    return period * np.arange(1, pieces + 1) / pieces


def _monodromy_pieces(model, period: float) -> int:
    """:data:`_MONODROMY_PIECES` per sun period (four for a sun-fixed excitation)."""
    return _MONODROMY_PIECES * len(_period_grid(model, period))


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
        cache_key = (key, grid.size, float(grid[-1]))
        if cache_key not in self._cache:
            start = time.perf_counter()
            dae = self._dae(variational, shifted)
            opts = _integrator_options(self.settings, jit=jit)
            self._cache[cache_key] = cached_integrator(
                key, self.settings.integrator, dae, 0.0, grid, opts
            )
            self.build_seconds += time.perf_counter() - start
        return self._cache[cache_key].function

    def take_background_builds(self) -> None:
        """Use the integrators compiled in the background since they were built interpreted
        (:meth:`~planetias.infrastructure.compiled_cache.CachedIntegrator.refreshed`). Call it
        between fits, never within one: the compiled and interpreted integrators agree only to
        their tolerances, and a Gauss-Newton fit whose cost changed integrator mid-way stalled
        ("no step lowers the cost", measured on a multiple-shooting identification)."""
        for key, entry in self._cache.items():
            if entry.pending is not None:
                self._cache[key] = entry.refreshed()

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
        :data:`_MONODROMY_PIECES` pieces a sun period, each from the identity, and the
        transition matrices are multiplied with their norm factored out, so a violently
        unstable orbit (the literal paper balance with stiff pins grows by e^1000 per period)
        gives its multiplier instead of an overflow. ``x0 = (I - Phi(P))^-1 x_P`` is exact for these
        linear equations whenever the orbit is not at a resonance (no multiplier at 1).
        """
        p = self._parameters(parameters)
        if self.model.n_states >= _MAGNUS_STATES:
            return self._magnus_orbit(p)
        period = self.model.excitation_period_of(p)
        n = self.model.n_states
        start = time.perf_counter()
        pieces = _monodromy_pieces(self.model, period)
        integrator = self.integrator(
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

        period = self.model.excitation_period_of(p)
        n = self.model.n_states
        start = time.perf_counter()
        product, forced, log_scale = magnus_monodromy(self.model, p)
        multipliers = _multipliers(product, log_scale)
        if log_scale > 0.0:
            orbit_x0 = np.full(n, np.nan)
        else:
            resolvent = np.eye(n) - product
            orbit_x0 = np.linalg.solve(resolvent, forced)
            integrator = self.integrator("period_end", False, _period_grid(self.model, period))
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
        period = self.model.excitation_period_of(p)
        start = time.perf_counter()
        integrator = self.integrator("period_end", False, _period_grid(self.model, period))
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
        period_s = self.model.excitation_period_of(p) / (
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
        return self.model.check_parameters(p)

    # -- records ---------------------------------------------------------------------------
    def output_grid(self, revolutions: float | None = None) -> np.ndarray:
        """Nominal carrier angles of the encoder samples [rad], ``2 pi k/PPR``, k = 1..K."""
        revs = self.settings.carrier_revolutions if revolutions is None else revolutions
        ppr = self.settings.samples_per_revolution
        count = round(revs * ppr)
        if count < 2:
            raise ValueError(f"a record of {revs=} at {ppr} samples/rev has fewer than 2 samples")
        return 2.0 * math.pi * np.arange(1, count + 1) / ppr

    def samples_per_period(self, parameters: np.ndarray | None = None) -> int | None:
        """Encoder samples in one excitation period of ``parameters``, when a whole number."""
        try:
            return self.model.excitation_lines(self.settings.samples_per_revolution, parameters)
        except ValueError:
            return None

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
            per_period = self.samples_per_period(p)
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
                    self.integrator("period", False, period_grid), orbit.initial_state, p
                )
                x = one[:, np.arange(grid.size) % per_period]
            else:
                x = self._call(self.integrator("record", False, grid), orbit.initial_state, p)
            x0 = orbit.initial_state
        else:
            start = time.perf_counter()
            x0 = model.static_initial_state(p)
            x = self._call(self.integrator("record", False, grid), x0, p)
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


def _first_line(text: str) -> str:
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else text


def _failure_angle(text: str) -> float | None:
    import re

    match = re.search(r"t = ([-+0-9.eE]+)", text)
    return float(match.group(1)) if match else None
