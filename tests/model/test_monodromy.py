"""The Magnus monodromy (model/monodromy.py) against independent references."""

import dataclasses

import numpy as np
import pytest
import scipy.linalg
from builders import table1_parameters

from planetias.model.dynamics import PlanetaryModel
from planetias.model.monodromy import expm_batch, magnus_monodromy
from planetias.model.parameters import ModelOptions, SimulationSettings, SunToothFault
from planetias.model.simulation import Simulator


def test_batched_exponential_matches_scipy():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(40, 9, 9)) * rng.uniform(0.01, 30.0, size=(40, 1, 1))
    got = expm_batch(a)
    for x, e in zip(a, got, strict=True):
        ref = scipy.linalg.expm(x)
        assert np.max(np.abs(e - ref)) < 1e-12 * np.max(np.abs(ref))


def test_magnus_multipliers_match_the_cvodes_monodromy():
    """On the torsional paper set with a faulty tooth (12 states), where the CVODES
    variational monodromy is cheap: every multiplier within 1e-3 of the largest.

    Measured: 5.9e-7 of the largest at the default 1260 steps; the uncorrected periodic
    state (I - Phi)^-1 x_P 2.8e-3 of the state off the CVODES orbit.
    """
    model = PlanetaryModel(table1_parameters("classical", fault=SunToothFault(0, 0.3)))
    sim = Simulator(model, SimulationSettings())
    p = model.nominal_parameters
    cvodes = sim.floquet_multipliers(p)
    reference = cvodes.floquet_multipliers
    product, forced, log_scale = magnus_monodromy(model, p)
    assert log_scale == 0.0
    got = np.linalg.eigvals(product)
    got = got[np.argsort(-np.abs(got))]
    scale = np.abs(reference[0])
    np.testing.assert_allclose(np.abs(got), np.abs(reference), rtol=0, atol=1e-3 * scale)
    x0 = np.linalg.solve(np.eye(model.n_states) - product, forced)
    orbit = cvodes.initial_state
    assert np.max(np.abs(x0 - orbit)) < 0.05 * np.max(np.abs(orbit))


@pytest.mark.slow
def test_translational_orbit_repeats_under_the_integrated_period_map():
    """The Magnus orbit after its one correction is a fixed point of the CVODES period map
    to the map's integration floor (measured 4.6e-8 of the state at rtol 1e-8)."""
    params = table1_parameters("classical", fault=SunToothFault(0, 0.3), pin_stiffness=1e8)
    params = dataclasses.replace(params, options=ModelOptions(dofs="translational_torsional"))
    model = PlanetaryModel(params)
    sim = Simulator(model, SimulationSettings())
    orbit = sim.floquet_multipliers()
    assert orbit.method == "magnus" and orbit.stable
    period = sim.integrator("check", False, np.array([model.excitation_period]))
    x0 = orbit.initial_state
    repeat = sim._call(period, x0, model.nominal_parameters)[:, -1]
    assert np.max(np.abs(repeat - x0)) < 1e-4 * np.max(np.abs(x0))
