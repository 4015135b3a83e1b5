"""Integrators over stretches of encoder lines, built once per model and reused.

Everything here integrates the model's own symbolic right-hand side (``PlanetaryModel``'s
``rhs_expression``) through :class:`~planetias.model.simulation.Simulator`'s integrator
factory with a start-angle offset as an extra parameter (``shifted=True``), so one integrator
serves every stretch of the same number of lines wherever it starts.

Two kinds:

* the *state* integrator, ``x0 -> x`` on ``m + 1`` grid points one line apart, JIT-compiled
  (0.6 s of gcc once; then 0.07 s per excitation period of the paper's set against 0.25 s
  interpreted), and mapped over parameter sets on threads for finite differences;
* the *variational* integrator, ``[x0; I] -> [x; Phi]`` with the fundamental matrix
  ``Phi = dx/dx0`` integrated as part of the ODE (``Phi' = A Phi``), exact to the integrator's
  tolerance and free of casadi issue #4383 (wrong forward sensitivities with three or more
  directions through CVODES). gcc takes 10-27 s over its 156 states, so the first process
  that needs it interprets it while a detached process compiles it into the compiled cache
  (:mod:`planetias.model.compiled_cache`); later processes load it compiled (0.26 s a period
  against 0.70 s interpreted, measured on the paper's set).

Casadi's own forward sensitivities are not used: one direction costs 3.7 times a plain
integration here (measured), eight directions 25 times, where a finite difference costs one
JIT-compiled integration.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from planetias.model.simulation import SimulationError, Simulator

__all__ = ["LineIntegrators"]


class LineIntegrators:
    """State and variational integrators over ``m`` encoder lines.

    Parameters
    ----------
    model : PlanetaryModel
        The symbolic model.
    settings : SimulationSettings
        Integrator and tolerances (its ``jit`` is replaced by ``jit`` below).
    ppr : int
        Lines per revolution [-].
    jit : bool
        JIT-compile the state integrator (falls back to the interpreter if gcc fails).
    threads : int
        Threads for mapped integrations (casadi ``map(..., 'thread', threads)``).
    """

    def __init__(self, model, settings, ppr: int, jit: bool = True, threads: int = 2):
        self.model = model
        self.ppr = int(ppr)
        self.step = 2.0 * math.pi / self.ppr
        self.jit = bool(jit)
        self.threads = max(1, int(threads))
        self.simulator = Simulator(model, dataclasses.replace(settings, jit=self.jit))
        self.n_states = model.n_states
        self._mapped: dict = {}
        self.build_seconds = 0.0

    def grid(self, lines: int) -> np.ndarray:
        """Relative grid of ``lines + 1`` points one line apart, from 0 [rad]."""
        return self.step * np.arange(int(lines) + 1)

    def state(self, lines: int):
        """The state integrator over ``lines`` lines (``x0``, ``p = [p; offset]``)."""
        start = time.perf_counter()
        key = f"ident_state_{int(lines)}"
        try:
            integrator = self.simulator.integrator(
                key, False, self.grid(lines), jit=self.jit, shifted=True
            )
        except RuntimeError:
            if not self.jit:
                raise
            self.jit = False  # no working compiler: interpret
            integrator = self.simulator.integrator(
                key + "_interpreted", False, self.grid(lines), jit=False, shifted=True
            )
        self.build_seconds += time.perf_counter() - start
        return integrator

    def variational(self, lines: int):
        """The variational integrator over ``lines`` lines (state ``[x; vec(Phi)]``)."""
        return self.simulator.integrator(
            f"ident_variational_{int(lines)}", True, self.grid(lines), jit=self.jit, shifted=True
        )

    def take_background_builds(self) -> None:
        """Between fits: use what compiled in the background meanwhile
        (:meth:`~planetias.model.simulation.Simulator.take_background_builds`)."""
        self.simulator.take_background_builds()

    def _map(self, lines: int, count: int):
        key = (int(lines), int(count))
        if key not in self._mapped:
            base = self.state(lines)
            self._mapped[key] = (
                base.map(count, "thread", min(self.threads, count)) if count > 1 else base
            )
        return self._mapped[key]

    def run(self, lines: int, x0: np.ndarray, p: np.ndarray, offset: float) -> np.ndarray:
        """States on the grid from ``x0`` at angle ``offset`` [rad]: shape (2n, lines + 1)."""
        return self.run_many(lines, x0[:, None], p[:, None], np.array([offset]))[0]

    def run_many(self, lines, x0s: np.ndarray, ps: np.ndarray, offsets: np.ndarray) -> list:
        """Several integrations at once, on threads: one (2n, lines + 1) array each.

        ``x0s`` (2n, c), ``ps`` (7, c), ``offsets`` (c,).
        """
        count = x0s.shape[1]
        if count == 0:
            return []
        integrator = self._map(lines, count)
        p_all = np.vstack([ps, np.asarray(offsets, dtype=float)[None, :]])
        try:
            out = integrator(x0=x0s, p=p_all)["xf"].full()
        except RuntimeError as exc:
            raise SimulationError(
                f"the integrator failed over {lines} lines at one of {count} parameter sets "
                f"(the last line of its message: {str(exc).strip().splitlines()[-1]})"
            ) from None
        width = int(lines) + 1
        return [out[:, k * width : (k + 1) * width] for k in range(count)]

    def run_variational(
        self, lines: int, x0: np.ndarray, p: np.ndarray, offset: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """States and fundamental matrices on the grid from ``x0`` at ``offset``.

        Returns
        -------
        x : ndarray (2n, lines + 1)
        phi : ndarray (lines + 1, 2n, 2n)
            ``d x(g_j) / d x0``.
        """
        n = self.n_states
        start = np.concatenate([np.asarray(x0, dtype=float), np.eye(n).ravel(order="F")])
        try:
            out = self.variational(lines)(x0=start, p=np.append(p, offset))["xf"].full()
        except RuntimeError as exc:
            raise SimulationError(
                f"the variational integrator failed over {lines} lines (the last line of its "
                f"message: {str(exc).strip().splitlines()[-1]})"
            ) from None
        x = out[:n]
        phi = out[n:].T.reshape(-1, n, n, order="F")
        return x, phi
