"""The forward-shooting rule behind every periodic-orbit search, on maps with known fixed points."""

import math

import numpy as np
import pytest

from planetias.model.periodic_shooting import (
    FORWARD_FLOOR,
    FORWARD_PERIODS,
    orbit_tolerance,
    shoot_forward,
)

FIXED = np.array([0.3, -1.2, 2.0])


def affine(rate, noise=0.0, seed=0):
    """x -> x* + rate (x - x*) (+ a floor of integration noise): fixed point x*."""
    rng = np.random.default_rng(seed)

    def period_map(x):
        end = FIXED + rate * (x - FIXED) + noise * rng.standard_normal(x.size)
        return end, {"from": x.copy()}

    return period_map


def test_a_fast_contraction_reaches_the_fixed_point():
    outcome = shoot_forward(affine(1e-4), np.zeros(3), orbit_tolerance(1e-8, 1e-8))
    assert outcome.accepted
    assert np.max(np.abs(outcome.end - FIXED)) < 1e-7 * np.max(np.abs(FIXED))
    # the smallest later correction over the first: the rate to the power periods - 1
    assert outcome.contraction == pytest.approx(1e-4 ** (outcome.periods - 1), rel=1e-3)
    assert outcome.periods <= 4
    np.testing.assert_array_equal(outcome.payload["from"], outcome.start)  # a consistent pair


def test_a_slow_contraction_gives_up_for_the_monodromy():
    outcome = shoot_forward(affine(0.5), np.zeros(3), orbit_tolerance(1e-8, 1e-8))
    assert not outcome.accepted and outcome.periods == 2


def test_corrections_that_stall_at_the_integration_floor_are_accepted():
    floor = 0.1 * FORWARD_FLOOR  # the map's own noise, below the floor but above tolerance
    outcome = shoot_forward(affine(1e-3, noise=floor), np.zeros(3), 1e-9)
    assert outcome.accepted
    assert np.max(np.abs(outcome.end - FIXED)) < 10 * floor


def test_a_stall_above_the_floor_is_not_an_orbit():
    outcome = shoot_forward(affine(1e-3, noise=10 * FORWARD_FLOOR), np.zeros(3), 1e-9)
    assert not outcome.accepted


def test_a_diverging_map_is_refused_at_once():
    def explode(x):
        return np.full_like(x, math.inf), None

    outcome = shoot_forward(explode, np.zeros(3), 1e-6)
    assert not outcome.accepted and outcome.periods == 1


def test_a_warm_start_on_the_orbit_is_accepted_after_one_period_unless_two_are_asked():
    tolerance = orbit_tolerance(1e-8, 1e-8, 100.0)
    warm = shoot_forward(affine(1e-4), FIXED + 1e-9, tolerance)
    assert warm.accepted and warm.periods == 1 and math.isnan(warm.contraction)
    two = shoot_forward(affine(1e-4), FIXED + 1e-9, tolerance, min_periods=2)
    assert two.accepted and two.periods == 2


def test_at_most_the_allowed_periods_are_integrated():
    calls = []

    def creeping(x):
        calls.append(1)
        return x + 0.25 ** len(calls), None  # contracts by 4, never below the tolerance

    outcome = shoot_forward(creeping, np.zeros(1), 1e-12)
    assert len(calls) == outcome.periods <= FORWARD_PERIODS
