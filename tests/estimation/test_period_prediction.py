"""The planet fault's prediction on one planet period (estimation/period_prediction.py).

Against an independent path: the line grid over the long period (the lcm of the sun's and
the planet's, 21 planet periods), a collocation on other nodes whose states are its steps'
ends, not the polynomials between them; both are resolved to RESOLUTION_TOLERANCE of the
mean speed, so they agree to twice that. The Jacobian against central differences of the
prediction itself (deterministic, so to 1e-6).
"""

from __future__ import annotations

import numpy as np
import pytest

from planetias.estimation.period_prediction import SUN_FIXED, PlanetPeriodPrediction
from planetias.estimation.prediction import RESOLUTION_TOLERANCE, PeriodicPrediction
from planetias.model.affine_form import AffineForm
from planetias.model.dynamics import PARAMETER_INDEX, PlanetaryModel
from planetias.model.fault_timing import excitation_lines
from planetias.model.structure import structural_value, structure_derivative
from planetias.scenarios.loader import load_scenario

PPR = 500
DIRECTIONS = ["planet_fault_loss", "load_torque", "mesh_damping_ratio", "encoder_offset"]


@pytest.fixture(scope="module")
def planet():
    scenario = load_scenario("paper/healthy")
    model = PlanetaryModel(scenario.parameters, fault_locations=("planet",))
    lines = excitation_lines(scenario.parameters.gearset, PPR, sun=True, planet=True)
    full = PeriodicPrediction(model, PPR, None, AffineForm(model), lines=lines)
    p = np.array(model.nominal_parameters, dtype=float)
    p[PARAMETER_INDEX["planet_fault_loss"]] = 0.29
    p[PARAMETER_INDEX["planet_fault_tooth"]] = 23.0
    p[PARAMETER_INDEX["planet_fault_planet"]] = 2.0
    p[PARAMETER_INDEX["load_torque"]] *= 1.07
    return full, PlanetPeriodPrediction(full), p


@pytest.mark.slow
def test_one_planet_period_predicts_what_the_line_grid_does_over_21(planet):
    full, period, p = planet
    # a baseline's tuned value moves the model's parts (estimation/baseline_fold.py)
    model = full.model
    pin = "planet_pin_stiffness"
    ds = structure_derivative(model, model.params, pin) * structural_value(pin).get(model.params)
    directions = [*DIRECTIONS, full.form.structure_direction(pin, p, ds)]
    ias_full, jac_full = full.jacobian(p, 0.004, directions)
    ias, jac = period.jacobian(p, 0.004, directions)
    assert ias.shape == ias_full.shape == (full.lines,)
    rms = float(np.sqrt(np.mean((ias - ias_full) ** 2)))
    assert rms < 2.0 * RESOLUTION_TOLERANCE * float(np.mean(ias_full))
    # the fault's signal itself is resolved, not only the mean
    assert float(np.std(ias_full)) > 1e3 * rms
    size = np.sqrt(np.mean(jac_full**2, axis=0))
    assert np.all(np.sqrt(np.mean((jac - jac_full) ** 2, axis=0)) < 1e-4 * size)


def test_the_jacobian_is_the_predictions_derivative(planet):
    _, period, p = planet
    _, jac = period.jacobian(p, 0.004, DIRECTIONS)
    for k, name in enumerate(DIRECTIONS):
        if name == "encoder_offset":
            h = 1e-7
            diff = (period.ias(p, 0.004 + h) - period.ias(p, 0.004 - h)) / (2 * h)
        else:
            h = 1e-4 * abs(p[PARAMETER_INDEX[name]])
            up, down = p.copy(), p.copy()
            up[PARAMETER_INDEX[name]] += h
            down[PARAMETER_INDEX[name]] -= h
            diff = (period.ias(up, 0.004) - period.ias(down, 0.004)) / (2 * h)
        size = float(np.sqrt(np.mean(jac[:, k] ** 2)))
        assert size > 0
        assert float(np.sqrt(np.mean((diff - jac[:, k]) ** 2))) < 1e-6 * size, name


@pytest.mark.parametrize("name", SUN_FIXED)
def test_anything_turning_with_the_sun_takes_the_long_period(planet, name):
    _, period, p = planet
    assert period.on_period(p, DIRECTIONS)
    q = p.copy()
    q[PARAMETER_INDEX[name]] = 1e-3 if "offset" not in name else 1e-6
    assert not period.on_period(q)
    assert not period.on_period(p, [*DIRECTIONS, name])
