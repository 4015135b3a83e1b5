"""The gears' predicted response at an encoder's lines, for a calibration at a light load.

A rig's "no load" run still has a drag torque, and the gears respond to it: on the paper's set
in proportion to the load (docs/validation.md, section 8), at the harmonics of the sun's
rotation relative to the carrier, exactly where one recording cannot tell the encoder's line
pattern from the gears. The scenario predicts that response: :func:`predicted_gear_response`
simulates the scenario at the recording's load and speed with ideal lines
(:class:`planetias.model.simulation.Simulator`, the same crossings as ``planetias record``),
reduces the edges like a recording (:func:`~planetias.diagnostics.line_calibration.line_pattern`)
and gives what
:func:`~planetias.diagnostics.line_calibration.calibrate_line_errors` subtracts, with the error
that subtraction leaves: the response simulated again with each of the model's uncertain
quantities moved by its uncertainty (:data:`UNCERTAINTY`), the differences added in
quadrature, order by order.

The prediction is of the scenario's own condition (the gearbox recorded may differ), and in
the scenario's frame: line 0 at the model's zero carrier angle, as ``planetias record`` lays
the lines. A disc whose index sits elsewhere on the carrier shifts the true response along
the lines; the bias stated is then a lower bound (at worst twice the response subtracted).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["UNCERTAINTY", "GearResponse", "predicted_gear_response"]

#: Relative uncertainty (one standard deviation) of what the predicted response rests on [-]:
#: the load a rig declares for its drag torque, and the mesh stiffness and damping that a
#: model never knows to 20 % (docs: DESIGN, "a model is a baseline"; the identification fits
#: both as nuisances).
UNCERTAINTY = {"load_torque": 0.2, "mesh_stiffness_factor": 0.2, "mesh_damping_ratio": 0.5}

#: Carrier revolutions simulated (a line pattern needs three; the periodic orbit repeats).
_REVOLUTIONS = 3


@dataclass(frozen=True)
class GearResponse:
    """The gears' predicted response in one recording, as its line pattern would hold it.

    Attributes
    ----------
    spectrum : ndarray, complex, shape (ppr // 2 + 1,)
        ``rfft`` of the relative interval by line (``LinePattern.spectrum``'s convention) of
        the noise-free, ideal-line recording of the scenario at ``load`` [-].
    bias : ndarray, shape (ppr // 2 + 1,)
        Standard deviation of the error of ``spectrum`` from the model's uncertainty, order
        by order [-].
    load : float
        Load simulated [N m].
    carrier_speed : float
        Carrier speed simulated [rad/s].
    contributions : dict
        Each uncertain quantity's share: its relative uncertainty and the rms change of the
        spectrum it makes over the gear orders, relative to the response's rms there [-].
    """

    spectrum: np.ndarray
    bias: np.ndarray
    load: float
    carrier_speed: float
    contributions: dict


def predicted_gear_response(
    scenario,
    load: float,
    carrier_speed: float,
    ppr: int,
    gear_orders=(),
    *,
    uncertain: bool = True,
    quiet: bool = True,
) -> GearResponse:
    """Simulate the scenario at ``load`` and ``carrier_speed`` and reduce it like a recording.

    Parameters
    ----------
    scenario : Scenario
        The gear set, shafts, damping and condition (its operating point is replaced).
    load : float
        Load torque [N m], >= 0 (0: no response, nothing simulated).
    carrier_speed : float
        Mean carrier speed of the recording [rad/s], > 0.
    ppr : int
        Encoder lines per revolution.
    gear_orders : array_like
        The gear orders [cycles/rev], for the contributions' rms.
    uncertain : bool
        Also simulate the moved models for ``bias`` (else ``bias`` is zero).
    quiet : bool
        No progress on stderr.

    Raises
    ------
    ValueError
        A load or speed out of range, naming it.
    SimulationError
        The simulation failed (an unstable orbit included).
    """
    from planetias.diagnostics.line_calibration import line_pattern
    from planetias.model.dynamics import PlanetaryModel
    from planetias.model.encoder_edges import END_LINES, FIRST_EDGE_LINE, RECORD_OVERSAMPLE
    from planetias.model.parameter_vector import PARAMETER_INDEX
    from planetias.model.simulation import Simulator

    from ...infrastructure.progress import step

    if not (math.isfinite(load) and load >= 0):
        raise ValueError(f"load={load!r} must be a number >= 0 [N m]")
    if not (math.isfinite(carrier_speed) and carrier_speed > 0):
        raise ValueError(f"carrier_speed={carrier_speed!r} must be a positive number [rad/s]")
    size = int(ppr) // 2 + 1
    if load == 0:
        zero = np.zeros(size)
        return GearResponse(zero.astype(complex), zero, 0.0, float(carrier_speed), {})
    model = PlanetaryModel(scenario.parameters)
    settings = dataclasses.replace(
        scenario.simulation,
        carrier_revolutions=_REVOLUTIONS + END_LINES / ppr,
        samples_per_revolution=int(ppr) * RECORD_OVERSAMPLE,
        steady_state="periodic",
    )
    simulator = Simulator(model, settings)
    nominal = model.nominal_parameters.copy()
    nominal[PARAMETER_INDEX["input_speed"]] = carrier_speed * model.ratio
    nominal[PARAMETER_INDEX["load_torque"]] = load

    def spectrum(p: np.ndarray) -> np.ndarray:
        crossings = simulator.run(parameters=p, floquet=False).carrier_pulse_times()
        edges = crossings[RECORD_OVERSAMPLE - 1 :: RECORD_OVERSAMPLE][1:-1]
        return line_pattern(edges, ppr, first_line=FIRST_EDGE_LINE).spectrum

    with step(f"predicting the gears' response at {load:g} N m", quiet=quiet):
        base = spectrum(nominal)
        k = np.unique(np.rint(np.asarray(gear_orders, dtype=float))).astype(int)
        k = k[(k >= 1) & (k < size)]
        scale = math.sqrt(float(np.mean(np.abs(base[k]) ** 2))) if k.size else 0.0
        variance = np.zeros(size)
        contributions = {}
        for name, u in UNCERTAINTY.items() if uncertain else ():
            moved = nominal.copy()
            moved[PARAMETER_INDEX[name]] *= 1.0 + u
            change = np.abs(spectrum(moved) - base) ** 2
            variance += change
            share = math.sqrt(float(np.mean(change[k]))) / scale if scale > 0 else 0.0
            contributions[name] = {"relative_uncertainty": u, "relative_change": share}
    return GearResponse(base, np.sqrt(variance), float(load), float(carrier_speed), contributions)
