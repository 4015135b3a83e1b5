"""Before the fits: the scenario checked against the recording, the start, the model's floor.

* :func:`check_gear_set`: a recording of another gear set is refused;
* :func:`coarse_search`: the whole-line alignment, the mesh stiffness factor and the load to
  start from, on a grid;
* :func:`model_floor`: how closely two independent computations of the model agree, the
  accuracy below which no residual means anything.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from planetias.diagnostics import check_gear_orders
from planetias.model.dynamics import PARAMETER_INDEX, PARAMETER_NAMES

from .data import MeasuredIAS
from .recording_quality import RecordingMismatchError

__all__ = ["FACTOR_GRID", "FACTOR_RANGE", "check_gear_set", "coarse_search", "model_floor"]

FACTOR_RANGE = 1.6
"""The mesh stiffness factor's coarse search spans ``[1/1.6, 1.6]`` [-]."""

FACTOR_GRID = 21
"""Points of that search, equally spaced in the logarithm (about 5 % apart) [-]: a stiffness
15 % off moves the set's resonances across the mesh harmonics and changes the carrier IAS by
as much as the IAS itself, so a fit from factor 1 can stop in another basin."""


def coarse_search(prediction, data: MeasuredIAS, reference: dict, factors=None):
    """The whole-line shift, the mesh stiffness factor and the load to start from.

    For each factor (``factors``; None: the reference's alone) the healthy orbit at the
    reference is predicted and, for each whole-line shift within half a mesh cycle, compared
    with the period average with its amplitude fitted: the equations are homogeneous in
    (state, load) without a transmission error, so the IAS fluctuation is proportional to the
    load and the best load of each pair is a linear least-squares gain.

    Returns
    -------
    (shift, factor, load) : (int, float, float)
        Lines [-], the factor [-] and the load [N m].
    """
    average = data.periodic_average(prediction.lines).mean
    measured = average - average.mean()
    half = prediction.ppr // (2 * prediction.model.params.gearset.ring_teeth)
    base = np.array([reference[n] for n in PARAMETER_NAMES])
    grid = [float(reference["mesh_stiffness_factor"])] if factors is None else list(factors)
    load = float(reference["load_torque"])
    best, best_cost = (0, grid[0], load), math.inf
    for factor in grid:
        p = base.copy()
        p[PARAMETER_INDEX["mesh_stiffness_factor"]] = factor
        predicted = prediction.ias(p, reference["encoder_offset"])
        predicted = predicted - predicted.mean()
        norm = float(predicted @ predicted)
        if not (norm > 0 and np.isfinite(norm)):
            continue
        for shift in range(-half, half + 1):
            moved = np.roll(measured, shift)  # element j holds the lines that were j - shift
            gain = float(moved @ predicted) / norm
            cost = float(np.sum((moved - gain * predicted) ** 2))
            if gain > 0 and cost < best_cost:
                best, best_cost = (shift, factor, gain * load), cost
    return best


def check_gear_set(model, ppr: int, lines: int, data: MeasuredIAS):
    """Refuse a recording whose lines say it is of another gear set.

    :func:`planetias.diagnostics.check_gear_orders` on the record (contiguous lines): its
    sharp lines must sit on the harmonics of ``Z_r/Z_s`` (or of a planet's or ring tooth's
    fault orders, ``Z_r/Z_p`` and ``N``) and its period scatter hold no periodic content of
    another period. Returns the check (None: too short or not contiguous to tell).

    Raises
    ------
    RecordingMismatchError
        They do not.
    """
    g = model.params.gearset
    contiguous = np.array_equal(np.diff(data.end_line), np.ones(data.size - 1))
    if not contiguous or data.revolutions * g.ring_teeth / g.sun_teeth < 4.0:
        return None
    faults = (g.ring_teeth / g.planet_teeth, float(g.planets))  # a planet's, a ring tooth's
    check = check_gear_orders(
        data.speed, ppr, g.ring_teeth / g.sun_teeth, lines_per_period=lines, fault_orders=faults
    )
    if check.consistent is False:
        raise RecordingMismatchError(f"{data.source}: {check.reason}", check)
    return check


def model_floor(prediction, simulation, p=None) -> float:
    """The model's numerical floor [rad/s rms]: two independent computations compared.

    The prediction at the parameters ``p`` (default the model's nominal ones) against the
    simulator's own record of them, made the way ``planetias record`` makes one (CVODES or
    IDAS at the scenario's tolerances, 16 samples a line, line crossings on a cubic Hermite
    interpolant,
    :func:`planetias.model.encoder_edges.ideal_edge_times`), over two excitation periods. Each
    is accurate to a few 1e-7 rad/s on the paper's set; a recording simulated without noise
    cannot be fitted more closely than they agree, and a residual is never weighted below it.
    """
    from planetias.model.encoder_edges import FIRST_EDGE_LINE, ideal_edge_times

    model = prediction.model
    lines = prediction.lines
    settings = dataclasses.replace(simulation, carrier_revolutions=2.0 * lines / prediction.ppr)
    p = model.nominal_parameters if p is None else np.asarray(p, dtype=float)
    times = ideal_edge_times(model, settings, prediction.ppr, parameters=p)
    data = MeasuredIAS.from_pulse_times(times, prediction.ppr, first_line=FIRST_EDGE_LINE)
    recorded = data.periodic_average(lines).mean
    predicted = prediction.ias(p, 0.0)
    return float(np.sqrt(np.mean((recorded - predicted) ** 2)))
