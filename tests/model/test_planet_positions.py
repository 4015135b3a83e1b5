"""A planet's position error as a direction of the model (issue 21's realistic baseline).

Oracles: models built afresh at the moved positions (``PlanetaryModel`` from the scenario's
parameters: a new potential-energy excitation, a new torque balance and a new symbolic
model), not the moved copies under test; their IAS differenced centrally.
"""

from __future__ import annotations

import numpy as np
import pytest

from planetias.estimation.prediction import PeriodicPrediction
from planetias.model.affine_form import AffineForm
from planetias.model.dynamics import PlanetaryModel
from planetias.model.planet_positions import (
    form_at,
    position_direction,
    position_error,
    position_error_names,
    with_position_errors,
)
from planetias.scenarios.loader import load_scenario

PPR = 2500


def _rebuilt_ias(params):
    model = PlanetaryModel(params)
    return PeriodicPrediction(model, PPR, 2, form=AffineForm(model)).ias(model.nominal_parameters)


@pytest.fixture(scope="module", params=["realistic/sun_eccentricity", "paper/sun_fault"])
def built(request):
    params = load_scenario(request.param).parameters
    model = PlanetaryModel(params)
    return params, model, AffineForm(model)


def test_the_moved_model_is_the_model_built_at_the_new_positions(built):
    params, model, form = built
    moved = with_position_errors(params, {"planet_1_position_error": 1e-3})
    expected = _rebuilt_ias(moved)
    got = PeriodicPrediction(model, PPR, 2, form=form_at(form, moved)).ias(model.nominal_parameters)
    change = np.max(np.abs(expected - _rebuilt_ias(params)))
    assert change > 1e-3  # the planet's position is seen
    # the same model to rounding: the mesh vectors of the translational model moved too
    # (left fixed, the realistic set's differed by 1.1e-4 of the change)
    assert np.max(np.abs(got - expected)) < 1e-9 * change


def test_the_direction_is_the_rebuilt_models_difference(built):
    params, model, form = built
    name = "planet_2_position_error"
    p = model.nominal_parameters
    _, jac = PeriodicPrediction(model, PPR, 2, form=form).jacobian(
        p, 0.0, [position_direction(form, p, name)]
    )
    h = 1e-6  # the mesh series' harmonics make a larger step's truncation 4e-6 at 4e-6 rad
    x = position_error(params, name)
    up = _rebuilt_ias(with_position_errors(params, {name: x + h}))
    down = _rebuilt_ias(with_position_errors(params, {name: x - h}))
    fd = (up - down) / (2 * h)
    rms = float(np.sqrt(np.mean(fd**2)))
    assert rms > 1.0  # rad/s per rad: seen
    assert float(np.sqrt(np.mean((jac[:, 0] - fd) ** 2))) < 1e-5 * rms


def test_names_and_refusals():
    params = load_scenario("paper/healthy").parameters
    assert position_error_names(3) == ("planet_1_position_error", "planet_2_position_error")
    assert position_error_names(1) == ()
    assert position_error(params, "planet_2_position_error") == 0.0  # none given: zero
    moved = with_position_errors(params, {"planet_2_position_error": 2e-4})
    assert moved.gearset.planet_position_errors == (0.0, 0.0, 2e-4)
    for bad in ("planet_0_position_error", "planet_3_position_error", "planet_x"):
        with pytest.raises(ValueError, match=bad):
            position_error(params, bad)
    teeth = ["gearset.teeth.sun=20", "gearset.teeth.planet=30", "gearset.teeth.ring=80",
             "gearset.planets=4"]  # fmt: skip
    other = load_scenario("paper/healthy", teeth).parameters
    model = PlanetaryModel(params, symbolic=False)
    with pytest.raises(ValueError, match="teeth and planets must stay"):
        model.excitation.on_gearset(other.gearset)
