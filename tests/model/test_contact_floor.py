"""A mesh cannot pull: the floor under the smoothed stiffness of a severely faulty mesh.

Tiers (DESIGN.md section 8): invariants (the floor is the stiffness above ``k0`` to the bit,
positive and rising below, C2 at ``k0`` by its own Taylor expansion, casadi and numpy the same;
no mesh of Table 1 negative at any loss up to 1, the floor idle up to 0.9; the numeric twin's
derivatives through the floor equal central differences of its values).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from planetias.model.contact_floor import FLOOR_FRACTION, casadi_floor, floor_and_slope
from planetias.model.dynamics import PlanetaryModel
from planetias.model.faults import FAULT_LOCATIONS
from planetias.model.parameter_vector import PARAMETER_INDEX
from planetias.scenarios.loader import load_scenario

K0 = 8.4e6  # about the floor of Table 1's sun-planet mesh [N/m]

LOSSES = {
    "sun": {"stiffness_loss": 1.0, "fault_tooth": 3.0},
    "planet": {"planet_fault_loss": 1.0, "planet_fault_tooth": 7.0, "planet_fault_planet": 1.0},
    "ring": {"ring_fault_loss": 1.0, "ring_fault_tooth": 11.0},
}


@pytest.fixture(scope="module")
def full():
    scenario = load_scenario("paper/healthy")
    return PlanetaryModel(scenario.parameters, fault_locations=FAULT_LOCATIONS)


def test_above_k0_the_floor_is_the_stiffness_to_the_bit_and_below_it_is_positive_and_rising():
    k = np.linspace(-6.0 * K0, 3.0 * K0, 9001)
    value, slope = floor_and_slope(k, K0)
    above = k >= K0
    assert np.array_equal(value[above], k[above])
    assert np.all(slope[above] == 1.0)
    assert np.all(value > 0.0)
    assert np.all(np.diff(value) >= 0.0)
    assert np.all(slope[~above] > 0.0) and np.all(slope[~above] <= 1.0)
    # a slack mesh: three floors below zero it keeps a millionth of the floor
    assert floor_and_slope(np.array([-3.0 * K0]), K0)[0][0] < 1e-5 * K0


def test_the_bend_meets_the_stiffness_with_its_slope_and_curvature():
    """C2 at ``k0``: ``k0 g(t)`` with ``g = exp(t - t^2/2) = 1 + t - t^3/3 + ...``, so just
    below ``k0`` the floor departs from ``k`` by ``h^3/(3 k0^2)``, a cubic (a C1 bend would
    depart by a square)."""
    for h in (1e-3 * K0, 1e-2 * K0):
        value, slope = floor_and_slope(np.array([K0 - h]), K0)
        departure = value[0] - (K0 - h)
        assert departure == pytest.approx(h**3 / (3.0 * K0**2), rel=2e-2)
        assert slope[0] == pytest.approx(1.0 - (h / K0) ** 2, rel=1e-6)


def test_the_slope_is_the_derivative_of_the_value():
    k = np.linspace(-4.0 * K0, 0.999 * K0, 201)
    step = 1e-6 * K0
    numeric = (floor_and_slope(k + step, K0)[0] - floor_and_slope(k - step, K0)[0]) / (2 * step)
    np.testing.assert_allclose(floor_and_slope(k, K0)[1], numeric, rtol=1e-6, atol=1e-12)


def test_casadi_and_numpy_floors_agree_with_their_derivative():
    x = ca.SX.sym("k")
    f = ca.Function("floor", [x], [casadi_floor(x, K0), ca.jacobian(casadi_floor(x, K0), x)])
    k = np.linspace(-5.0 * K0, 3.0 * K0, 801)
    value, slope = (np.asarray(v.full()).ravel() for v in f.map(k.size)(k[None, :]))
    expected, expected_slope = floor_and_slope(k, K0)
    np.testing.assert_allclose(value, expected, rtol=1e-14, atol=0.0)
    np.testing.assert_allclose(slope, expected_slope, rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("location", sorted(LOSSES))
def test_no_mesh_of_table_1_pulls_at_a_whole_tooth_lost(full, location):
    """At a loss of 1 the smoothed series would take the faulty meshes to -3.6e7 N/m (sun) and
    -4.8e7 N/m (ring; measured without the floor); with it every mesh stays positive, and the
    faulty meshes go slack (below the floor) while the tooth is alone in contact."""
    phi = np.linspace(0.0, 2.0 * np.pi, 40001)
    p = full.parameter_vector(**LOSSES[location])
    sun, ring = (np.asarray(v.full()) for v in full.mesh_stiffness.map(phi.size)(phi[None, :], p))
    assert np.all(sun > 0.0) and np.all(ring > 0.0)
    floors = FLOOR_FRACTION * np.array(
        [full.excitation.mean_sun_planet, full.excitation.mean_ring_planet]
    )
    lowest = min(sun.min() / floors[0], ring.min() / floors[1])
    assert lowest < 1e-2  # slack: a hundredth of the floor


@pytest.mark.parametrize("location", sorted(LOSSES))
def test_the_floor_is_idle_up_to_a_loss_of_0_9(full, location):
    """What makes every result computed before the floor stand: at 0.9 the lowest mesh of Table
    1 is 2.5e7 N/m (sun) and 1.24e7 N/m (ring) against floors of 8.4e6 and 8.6e6 N/m."""
    phi = np.linspace(0.0, 2.0 * np.pi, 40001)
    values = {k: 0.9 if k.endswith("loss") else v for k, v in LOSSES[location].items()}
    p = full.parameter_vector(**values)
    sun, ring = (np.asarray(v.full()) for v in full.mesh_stiffness.map(phi.size)(phi[None, :], p))
    assert sun.min() > FLOOR_FRACTION * full.excitation.mean_sun_planet
    assert ring.min() > FLOOR_FRACTION * full.excitation.mean_ring_planet


@pytest.mark.parametrize(
    ("location", "loss", "derivative"),
    [
        ("sun", "stiffness_loss", "d_loss"),
        ("planet", "planet_fault_loss", "d_planet_loss"),
        ("ring", "ring_fault_loss", "d_ring_loss"),
    ],
)
def test_the_numeric_twin_differentiates_through_the_floor(full, location, loss, derivative):
    """At a loss of 0.96 the floor acts on the faulty meshes; the numeric twin's loss and
    carrier-angle derivatives still equal central differences of its own values, and its
    values equal the casadi model's."""
    phi = np.linspace(0.0, 2.0 * np.pi, 20001)
    values = {k: 0.96 if k.endswith("loss") else v for k, v in LOSSES[location].items()}
    p = full.parameter_vector(eccentricity_a=0.2, eccentricity_b=-0.1, **values)
    twin = full.excitation.model_values_of(phi, p)
    sun, ring = (np.asarray(v.full()) for v in full.mesh_stiffness.map(phi.size)(phi[None, :], p))
    model_k = np.vstack([sun, ring])
    np.testing.assert_allclose(twin.k, model_k, rtol=1e-9, atol=1e-9 * model_k.max())
    floor = FLOOR_FRACTION * full.excitation.mean_sun_planet
    assert np.mean(twin.k < floor) > 1e-4  # the floor is acting
    h = 1e-7
    up, down = p.copy(), p.copy()
    up[PARAMETER_INDEX[loss]] += h
    down[PARAMETER_INDEX[loss]] -= h
    numeric = (
        full.excitation.model_values_of(phi, up).k - full.excitation.model_values_of(phi, down).k
    ) / (2 * h)
    exact = getattr(twin, derivative)
    np.testing.assert_allclose(exact, numeric, rtol=0.0, atol=2e-6 * np.abs(exact).max())
    dphi = 1e-7
    numeric_phi = (
        full.excitation.model_values_of(phi + dphi, p).k
        - full.excitation.model_values_of(phi - dphi, p).k
    ) / (2 * dphi)
    # the spline's slope is continuous, its curvature jumps at knots: a second-order error
    np.testing.assert_allclose(
        twin.d_phi, numeric_phi, rtol=0.0, atol=1e-4 * np.abs(twin.d_phi).max()
    )
