"""Simulated encoder recordings for twin experiments, with the same encoder model as the fit.

:func:`ideal_pulse_times` integrates the model on the shifted line grid of
:class:`~.observation.EncoderObservation` and places every rising edge at its line crossing
(one Newton step from the grid, 1e-5 rad/s rms from crossings found on a 64-times finer
grid). The encoder's artefacts are then :func:`planetias.diagnostics.add_encoder_artefacts`'s, as in
``planetias record``. Such records are what the tests and ``benchmarks/identify.py``
identify; a twin experiment then fits the same equations
it was simulated with, and the recovery is judged against the reported uncertainty.
"""

from __future__ import annotations

import math

import numpy as np

from planetias.model.dynamics import PARAMETER_INDEX

from .integration import LineIntegrators
from .observation import EncoderObservation
from .periodic_fit import PeriodicModel, lines_per_period

__all__ = ["ideal_pulse_times"]


def ideal_pulse_times(
    integrators: LineIntegrators,
    parameters: np.ndarray,
    intervals: int,
    *,
    first_line: int = 1,
    encoder_offset: float = 0.0,
    start: str = "periodic",
) -> np.ndarray:
    """Rising-edge times of ``intervals + 1`` consecutive lines from ``first_line`` [s].

    Parameters
    ----------
    integrators : LineIntegrators
        Integrators of the model.
    parameters : ndarray (7,)
        Model parameter vector (:data:`~planetias.model.dynamics.PARAMETER_NAMES`).
    intervals : int
        Line intervals of the record (pulses - 1).
    first_line : int
        Encoder line of the first edge.
    encoder_offset : float
        Angle of the encoder's line 0 from the model's zero [rad].
    start : {'periodic', 'static'}
        Start on the periodic orbit (a stationary record: one period is integrated and
        repeated), or from the static deflection at the first line (a transient, integrated
        over the whole record).
    """
    if start not in ("periodic", "static"):
        raise ValueError(f"{start=} is not 'periodic' or 'static'")
    model = integrators.model
    obs = EncoderObservation(model, integrators.ppr)
    p = np.asarray(parameters, dtype=float)
    omega_c = p[PARAMETER_INDEX["input_speed"]] / model.ratio
    step = 2.0 * math.pi / integrators.ppr
    offset = first_line * step + obs.grid_offset(encoder_offset)
    count = int(intervals) + 1
    if start == "periodic":
        lines = lines_per_period(model, integrators.ppr)
        periodic = PeriodicModel(integrators, obs, lines)
        orbit = periodic.orbit(p, offset)
        rate = periodic.carrier_rate_derivative(orbit.states, p, offset)
        eps = obs.crossing_shift(orbit.states[:, :-1], omega_c, rate[:-1])
        k = np.arange(count)
        return (offset + k * step + eps[k % lines]) / omega_c
    x0 = model.static_initial_state(p)
    states = integrators.run(count - 1, x0, p, offset)
    grid = offset + integrators.grid(count - 1)
    return obs.pulse_times(states, grid, omega_c, obs.carrier_rate_derivative(states, p, grid))
