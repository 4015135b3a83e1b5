"""The collocation over a period that is not whole encoder lines (model/period_collocation.py).

Invariants: the collocation polynomial's weights reproduce the tableau at the nodes and the
step's end (two derivations: the weights integrate the Lagrange polynomials, the tableau is
built by quadrature and ``d = a^-T b``); the states read at a step's end are the next step's
start, which the step map gives; the sensitivities read between the nodes are the central
differences of the same reading (deterministic, so to 1e-6).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetias.model.affine_form import ANGLE
from planetias.model.collocation import GaussLegendre
from planetias.model.dynamics import PARAMETER_INDEX, PlanetaryModel
from planetias.model.fault_timing import excitation_period
from planetias.model.period_collocation import PeriodCollocation, dense_weights
from planetias.scenarios.loader import load_scenario


@pytest.mark.parametrize("stages", [1, 2, 3, 5])
def test_the_weights_give_the_stage_values_and_the_step_end(stages):
    tab = GaussLegendre.of(stages)
    integrated, through = dense_weights(tab.c, np.concatenate([tab.c, [0.0, 1.0]]))
    # at the nodes: Y_q = x_q + h alpha (a Y_v), and the velocity polynomial passes Y_v
    np.testing.assert_allclose(integrated[:stages], tab.a, atol=1e-13)
    np.testing.assert_allclose(through[:stages, 1:], np.eye(stages), atol=1e-13)
    np.testing.assert_allclose(through[stages], np.eye(stages + 1)[0], atol=1e-13)
    # at the end: the positions' weights are b, the velocities' the extrapolation sign, d
    np.testing.assert_allclose(integrated[-1], tab.b, atol=1e-13)
    np.testing.assert_allclose(through[-1], np.concatenate([[tab.sign], tab.d]), atol=1e-11)


def _planet_set(ppr=500):
    scenario = load_scenario("paper/healthy")
    model = PlanetaryModel(scenario.parameters, fault_locations=("planet",))
    p = np.array(model.nominal_parameters, dtype=float)
    p[PARAMETER_INDEX["planet_fault_loss"]] = 0.37
    p[PARAMETER_INDEX["planet_fault_tooth"]] = 11.0
    p[PARAMETER_INDEX["load_torque"]] *= 0.93
    period = excitation_period(scenario.parameters.gearset, sun=False, planet=True)
    return model, p, period


def test_a_state_read_at_a_step_s_end_is_the_next_step_s_start():
    model, p, period = _planet_set()
    steps = 400
    h = period / steps
    # just before the ends of a few steps, and in the middle of others
    ends = np.array([10, 57, 398]) * h + (1.0 - 1e-12) * h
    grid = PeriodCollocation(model, period, steps, ends, stages=5)
    solution = grid.periodic(p, 0.3)
    read = grid.states(solution)
    start = solution.step_states[[11, 58, 399]]
    scale = np.abs(solution.step_states).max(axis=0)
    np.testing.assert_allclose(read.T / scale, start / scale, atol=1e-9)


def test_the_states_repeat_over_the_period():
    model, p, period = _planet_set()
    angles = np.array([0.123, 0.123 + period, 0.123 + 5 * period])
    grid = PeriodCollocation(model, period, 300, angles)
    read = grid.states(grid.periodic(p, 0.0))
    np.testing.assert_allclose(read[:, 1], read[:, 0], rtol=0, atol=1e-12 * np.abs(read).max())
    np.testing.assert_allclose(read[:, 2], read[:, 0], rtol=0, atol=1e-12 * np.abs(read).max())


@pytest.mark.parametrize(
    ("direction", "step"),
    # relative steps (an angle's in rad) between the rounding of the periodic solve and the
    # curvature: the mesh harmonics' in the angle (a line is 1.3e-2 rad at 500 PPR), a
    # resonance's in the speed
    [
        ("planet_fault_loss", 1e-4),
        ("load_torque", 1e-4),
        ("mesh_damping_ratio", 1e-4),
        ("input_speed", 1e-5),
        (ANGLE, 1e-7),
    ],
)
def test_the_sensitivities_between_the_nodes_are_the_readings_derivative(direction, step):
    model, p, period = _planet_set()
    rng = np.random.default_rng(5)
    angles = np.sort(rng.uniform(0.0, period, 40))  # anywhere in the steps
    grid = PeriodCollocation(model, period, 500, angles)
    offset = 0.2
    derivative = grid.sensitivities(grid.periodic(p, offset), [direction])[0]

    def read(shift):
        q = p.copy()
        if direction == ANGLE:
            return grid.states(grid.periodic(q, offset + shift))
        q[PARAMETER_INDEX[direction]] += shift
        return grid.states(grid.periodic(q, offset))

    base = step if direction == ANGLE else step * abs(p[PARAMETER_INDEX[direction]])
    difference = (read(base) - read(-base)) / (2.0 * base)
    scale = np.abs(derivative).max(axis=1, keepdims=True)
    assert np.all(scale > 0)
    np.testing.assert_allclose(difference / scale, derivative / scale, atol=1e-6)


def test_bad_periods_and_steps_are_refused():
    model, _, period = _planet_set()
    with pytest.raises(ValueError, match="period=-1"):
        PeriodCollocation(model, -1.0, 100, [0.0])
    with pytest.raises(ValueError, match="steps=0"):
        PeriodCollocation(model, period, 0, [0.0])
    with pytest.raises(ValueError, match=r"period=nan"):
        PeriodCollocation(model, math.nan, 100, [0.0])
