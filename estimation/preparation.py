"""Before the fits: the scenario checked against the recording, the start, the floor.

Three steps of :meth:`.identify.Identifier.identify` that look at the recording and the model
before any candidate is fitted:

* :func:`check_gear_set`: a recording of another gear set is refused;
* :func:`coarse_search`: the whole-line alignment, the mesh stiffness factor and the load to
  start from, on a grid;
* :func:`numerical_floor`: the prediction's own error, which sets the residuals' scale on a
  noise-free recording.
"""

from __future__ import annotations

import math

import numpy as np

from planetias.diagnostics import check_gear_orders
from planetias.model.dynamics import PARAMETER_INDEX, PARAMETER_NAMES

from .data import MeasuredIAS, RecordingMismatchError

__all__ = [
    "FACTOR_GRID",
    "FACTOR_RANGE",
    "FLOOR_MARGIN",
    "check_gear_set",
    "coarse_search",
    "numerical_floor",
]

FACTOR_RANGE = 1.6
"""The mesh stiffness factor's coarse search spans ``[1/1.6, 1.6]`` [-]."""

FACTOR_GRID = 21
"""Points of that search, equally spaced in the logarithm (about 5 % apart) [-]."""

FLOOR_MARGIN = 4.0
"""The numerical floor used is this many times the measured disagreement of two
predictions (:func:`numerical_floor`) [-]."""


def coarse_search(identifier, data: MeasuredIAS, reference: dict, factors=None):
    """The whole-line shift, the mesh stiffness factor and the load to start from.

    For each factor on a grid (``factors``; None: the reference's alone) the healthy
    model's orbit at the reference is predicted (integrated from the static state over
    three periods, on threads; the paper's set contracts by 1e-4 a period) and, for
    each whole-line shift within half a mesh cycle, compared with the period average
    with its amplitude fitted: the equations are homogeneous in (state, load), so the
    IAS fluctuation is proportional to the load and the best load of each pair is a
    linear least-squares gain. Why a grid over the factor: a stiffness off by 15 %
    moves the set's resonances across the mesh harmonics and changes the carrier IAS by
    as much as the IAS itself (0.037 against 0.039 rad/s rms on paper/sun_fault with a
    23 mm face width fitted by the 20 mm scenario, measured); Gauss-Newton from factor 1
    then stopped at a residual 30 times the noise, load 60 N m for 75.

    Returns
    -------
    (shift, factor, load) : (int, float, float)
        Lines [-], the factor [-] and the load [N m].
    """
    average = data.periodic_average(identifier.lines).mean
    measured = average - average.mean()
    half = identifier.ppr // (2 * identifier.model.params.gearset.ring_teeth)
    names = PARAMETER_NAMES
    base = np.array([reference[n] for n in names])
    grid = [float(reference["mesh_stiffness_factor"])] if factors is None else list(factors)
    ps = []
    for factor in grid:
        p = base.copy()
        p[PARAMETER_INDEX["mesh_stiffness_factor"]] = factor
        ps.append(p)
    offset = reference["encoder_offset"]
    starts = [identifier.model.static_initial_state(p) for p in ps]
    predictions, _ = identifier.periodic.predict_from(ps, [offset] * len(ps), starts, 3)
    load = float(reference["load_torque"])
    best = (0, grid[0], load)
    best_cost = math.inf
    for factor, predicted in zip(grid, predictions, strict=True):
        predicted = predicted - predicted.mean()
        norm = float(predicted @ predicted)
        if not (norm > 0 and np.isfinite(norm)):
            continue
        for shift in range(-half, half + 1):
            # phases (line + shift) mod L: element j holds the lines that were j - shift
            moved = np.roll(measured, shift)
            gain = float(moved @ predicted) / norm
            cost = float(np.sum((moved - gain * predicted) ** 2))
            if gain > 0 and cost < best_cost:
                best, best_cost = (shift, factor, gain * load), cost
    return best


def check_gear_set(identifier, data: MeasuredIAS):
    """Refuse a recording whose lines say it is of another gear set.

    :func:`planetias.diagnostics.check_gear_orders` on the record (contiguous lines):
    its sharp lines must sit on the harmonics of ``Z_r/Z_s`` and its period scatter hold
    no periodic content. Returns the check (``consistent`` None: cannot tell).

    Raises
    ------
    RecordingMismatchError
        They do not.
    """
    g = identifier.model.params.gearset
    contiguous = np.array_equal(np.diff(data.end_line), np.ones(data.size - 1))
    if not contiguous or data.revolutions * g.ring_teeth / g.sun_teeth < 4.0:
        return None
    check = check_gear_orders(
        data.speed, identifier.ppr, g.ring_teeth / g.sun_teeth, lines_per_period=identifier.lines
    )
    if check.consistent is False:
        raise RecordingMismatchError(f"{data.source}: {check.reason}", check)
    return check


def numerical_floor(identifier, p: np.ndarray, encoder_offset: float = 0.0) -> dict:
    """The prediction's own error [rad/s rms], which no fit can go below.

    Two parts, measured at the parameters ``p``:

    * *integration*: the orbit integrated on a grid started half a period later (the
      adaptive integrator's steps fall elsewhere) and turned back by as many lines; the
      rms difference is what two independent integrations disagree by, the error of a
      recording simulated as carefully included (0.4-0.8e-6 rad/s on the paper's set at
      rtol 1e-8, measured);
    * *observation*: a fifth of the second-order term of the line crossings
      (:meth:`.observation.EncoderObservation.second_order_shift`), a bound on the
      third-order remainder (about a tenth of it).

    ``total`` adds them in quadrature, times :data:`FLOOR_MARGIN`. On a noise-free
    recording these, not the period scatter, set the scale of the residuals: without
    them the healthy fit of every noise-free recording stopped with "no step lowers the
    cost" at residuals of 1e5 noise units (issue 9). The margin: a prediction's own
    evaluation noise (the orbit's acceptance and the integrator's steps move with the
    parameters) is about as large as the disagreement measured here, and at one unit a
    residual the cost could not resolve differences of the size of the information
    criteria's penalties; a noise-free healthy record then read "eccentricity" at a depth
    of 0.018 (measured, December 2026).
    """
    lines = identifier.lines
    turn = lines // 2
    base, orbit = identifier.periodic.predict(p, encoder_offset)
    moved, _ = identifier.periodic.predict(p, encoder_offset + turn * identifier.observation.step)
    integration = float(np.sqrt(np.mean((np.roll(moved, turn) - base) ** 2)))
    first = identifier.periodic.phase_ias(
        orbit.states, p[PARAMETER_INDEX["input_speed"]] / identifier.model.ratio
    )
    second = float(np.sqrt(np.mean((base - first) ** 2)))
    observation = 0.2 * second
    return {
        "integration": integration,
        "observation": observation,
        "total": FLOOR_MARGIN * math.hypot(integration, observation),
    }


# -- the identification ----------------------------------------------------------------
