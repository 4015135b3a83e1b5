"""The load held as a torque by a brake disc on the carrier shaft (issue 12)."""

import dataclasses

import numpy as np
import pytest
from builders import table1_parameters

from planetias.model.dynamics import PlanetaryModel
from planetias.model.parameters import SimulationSettings, SunToothFault
from planetias.model.simulation import Simulator


def braked(balance, inertia=0.05):
    params = table1_parameters(balance, fault=SunToothFault(0, 0.3))
    shafts = dataclasses.replace(params.shafts, brake_inertia=inertia)
    stiffness = dataclasses.replace(params.stiffness, fault_harmonics=60)  # a faster build
    return dataclasses.replace(params, shafts=shafts, stiffness=stiffness)


@pytest.mark.parametrize("balance", ["paper", "classical"])
def test_a_brake_makes_the_mean_output_torque_the_load(balance):
    """Averaged over the periodic state, the disc's acceleration and its damper's rate vanish:
    the carrier shaft delivers exactly the load (with both shaft ends held at speed it is
    74.97 of 75 N m, the time-varying meshes moving the mean twist)."""
    model = PlanetaryModel(braked(balance))
    assert model.dofs[-1] == "brake"
    load = model.params.operating.load_torque
    assert model.static_state().shaft_torques["carrier"] == pytest.approx(load, rel=1e-12)
    sol = Simulator(model, SimulationSettings(carrier_revolutions=0.25)).run(floquet=False)
    torques = model.shaft_torques(sol.displacement.T)
    assert abs(torques["carrier"].mean() - load) < 1e-6 * load
    assert np.ptp(torques["carrier"]) > 1e-3  # the shaft does vibrate: not a constant
    if balance != "paper":  # the literal Eqs. 1-4 do not balance torques (section 1)
        assert abs(model.ratio * torques["sun"].mean() - load) < 1e-6 * load
