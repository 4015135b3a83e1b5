"""Mesh stiffness of the sun-planet and ring-planet meshes (Eqs. 12-13)."""

import json
import math

import numpy as np
import pytest

from planetias.model.geometry import PlanetaryGearSet
from planetias.model.mesh_stiffness import (
    mesh_kinematics,
    mesh_stiffness_per_planet,
    pair_stiffness,
)
from planetias.model.parameters import StiffnessOptions, SunEccentricity, SunToothFault
from planetias.model.stiffness_summary import stiffness_summary


def table1(face_width=20e-3, **kw):
    return PlanetaryGearSet(
        3, 21, 31, 84, 1.5e-3, math.radians(20), face_width, (2.12, 0.32, 0.58, 4.79), 39e-3, **kw
    )


GEARSET = table1()
GRID = np.linspace(0.0, 1.0, 2001)


def iso_single_stiffness(z1, z2, x1=0.0, x2=0.0):
    """ISO 6336-1 method B theoretical single stiffness c'_th = 1/q' [N/(mm um)], spur gears."""
    inv2 = 0.0 if math.isinf(z2) else 1.0 / z2
    q = (
        0.04723
        + 0.15551 / z1
        + 0.25791 * inv2
        - 0.00635 * x1
        - 0.11654 * x1 / z1
        - 0.00193 * x2
        - 0.24188 * x2 * inv2
        + 0.00529 * x1**2
        + 0.00182 * x2**2
    )
    return 1.0 / q


@pytest.mark.parametrize("mesh", ["sun_planet", "ring_planet"])
def test_pair_curve_spans_the_textbook_contact_ratio(mesh):
    pair = pair_stiffness(GEARSET, mesh)
    expected = (
        GEARSET.sun_planet_contact_ratio
        if mesh == "sun_planet"
        else GEARSET.ring_planet_contact_ratio
    )
    assert pair.contact_ratio == pytest.approx(expected, rel=1e-13)
    assert pair.u[0] == pytest.approx(-pair.approach, abs=1e-15)
    assert pair.u[-1] - pair.u[0] == pytest.approx(expected, rel=1e-13)
    assert np.all(pair.stiffness > 0)
    assert pair(np.array([-pair.approach - 1e-9, pair.recess + 1e-9])).tolist() == [0.0, 0.0]


@pytest.mark.parametrize("mesh", ["sun_planet", "ring_planet"])
def test_total_stiffness_is_positive_periodic_and_a_sum_of_pairs(mesh):
    pair = pair_stiffness(GEARSET, mesh)
    total = pair.mesh_total(GRID)
    assert np.all(total > 0)
    np.testing.assert_allclose(pair.mesh_total(GRID + 1.0), total, rtol=1e-12)
    np.testing.assert_allclose(pair.mesh_total(GRID - 7.0), total, rtol=1e-12)
    brute = sum(pair(GRID + n) for n in range(-4, 5))
    np.testing.assert_allclose(total, brute, rtol=1e-12)


@pytest.mark.parametrize("mesh", ["sun_planet", "ring_planet"])
def test_double_contact_fraction_is_contact_ratio_minus_one(mesh):
    pair = pair_stiffness(GEARSET, mesh)
    u = (np.arange(20000) + 0.5) / 20000
    pairs = sum((pair(u + n) > 0).astype(int) for n in range(-3, 4))
    assert set(np.unique(pairs)) == {1, 2}
    assert np.mean(pairs == 2) == pytest.approx(pair.contact_ratio - 1.0, abs=1e-4)


def test_pair_stiffness_is_cached():
    fresh = table1(face_width=21e-3)  # not cached yet
    assert pair_stiffness(fresh, "sun_planet") is pair_stiffness(fresh, "sun_planet")
    assert pair_stiffness(fresh, "ring_planet") is not pair_stiffness(fresh, "sun_planet")


def test_stiffness_scales_with_face_width():
    wide = pair_stiffness(table1(face_width=40e-3), "sun_planet")
    narrow = pair_stiffness(GEARSET, "sun_planet")
    np.testing.assert_allclose(wide.stiffness, 2 * narrow.stiffness, rtol=1e-12)


def test_center_distance_change_moves_pressure_angle_and_contact_ratio():
    g = GEARSET
    delta = 20e-6
    pair = pair_stiffness(g, "sun_planet", center_distance_change=delta)
    a = g.center_distance + delta
    alpha_w = math.acos((g.sun.base_radius + g.planet.base_radius) / a)
    path = (
        math.sqrt(g.sun.tip_radius_actual**2 - g.sun.base_radius**2)
        + math.sqrt(g.planet.tip_radius_actual**2 - g.planet.base_radius**2)
        - a * math.sin(alpha_w)
    )
    assert pair.contact_ratio == pytest.approx(path / g.sun.base_pitch, rel=1e-12)
    assert mesh_kinematics(g, "sun_planet", delta).operating_pressure_angle == pytest.approx(
        alpha_w, rel=1e-13
    )
    nominal = pair_stiffness(g, "sun_planet")
    assert pair.fourier(0).mean < nominal.fourier(0).mean  # relieved mesh is softer


def test_root_clamp_and_foundation_options_order_the_stiffness():
    means = {
        (root, foundation): pair_stiffness(
            GEARSET, "sun_planet", root=root, fillet_foundation=foundation
        )
        .fourier(0)
        .mean
        for root in ("base_circle", "root_circle")
        for foundation in (False, True)
    }
    assert means["base_circle", False] > means["root_circle", False]
    assert means["root_circle", False] > means["root_circle", True]
    assert means["base_circle", False] > means["base_circle", True]


def test_iso_helper_reproduces_the_iso_tr_6336_30_example():
    """ISO/TR 6336-30 example 1 (z 17/103, x 0.145/0, beta 15.8 deg): c'_th = 17.856."""
    beta = math.radians(15.8)
    beta_b = math.asin(math.sin(beta) * math.cos(math.radians(20)))
    zn = [z / (math.cos(beta_b) ** 2 * math.cos(beta)) for z in (17, 103)]
    assert iso_single_stiffness(zn[0], zn[1], 0.145, 0.0) == pytest.approx(17.856, abs=2e-3)


def test_single_pair_stiffness_against_iso_6336_single_stiffness():
    """Independent check (docs/validation.md section 3.4): ISO 6336-1 c' = C_M c'_th, C_M = 0.8.

    The ISO value includes the gear body, so it is compared with the root-clamped teeth plus
    the fillet foundation; the tolerance (15 %) is the spread between published potential
    energy and ISO values, not a quadrature tolerance.
    """
    pair = pair_stiffness(GEARSET, "sun_planet", fillet_foundation=True)
    per_width = pair.stiffness.max() / GEARSET.face_width * 1e-9  # N/(mm um)
    c_prime = 0.8 * iso_single_stiffness(21, 31)
    assert per_width == pytest.approx(c_prime, rel=0.15)


def test_fourier_fit_of_the_healthy_mesh_with_15_harmonics():
    for mesh in ("sun_planet", "ring_planet"):
        pair = pair_stiffness(GEARSET, mesh)
        series = pair.fourier(15)
        error = series.fit_error
        assert error.rms < 0.08  # Gibbs at the contact jumps; docs/validation.md 3.5
        assert error.max < 0.55  # the series passes the midpoint of each jump
        assert series.mean == pytest.approx(pair.curve.integral(), rel=1e-10)
        u = np.arange(4096) / 4096
        from planetias.model.fourier import FourierSeries

        sampled = FourierSeries.fit(u, pair.mesh_total(u), 1.0, 15)
        np.testing.assert_allclose(sampled.cos, series.cos, atol=2e-3 * series.mean)


def test_per_planet_stiffness_uses_the_mesh_phases():
    g = GEARSET
    phi = np.linspace(0.0, g.excitation_period, 500)
    sun = mesh_stiffness_per_planet(g, "sun_planet", phi)
    ring = mesh_stiffness_per_planet(g, "ring_planet", phi)
    cycles = g.ring_teeth * phi / (2 * np.pi)
    pair = pair_stiffness(g, "ring_planet")
    for i in range(g.planets):
        np.testing.assert_allclose(ring[i], pair.mesh_total(cycles + g.ring_planet_phases[i]))
    assert sun.shape == (3, 500)


def test_summary_is_json_serialisable():
    summary = stiffness_summary(
        GEARSET,
        StiffnessOptions(),
        SunToothFault(kind="thickness", stiffness_loss=None, thickness_reduction=30e-6),
        SunEccentricity(model="geometric", eccentricity=10e-6),
    )
    text = json.dumps(summary)
    assert "fourier_fit_error" in text
    sp = summary["sun_planet"]
    assert sp["min"] < sp["mean"] < sp["max"]
    assert sp["contact_ratio"] == pytest.approx(GEARSET.sun_planet_contact_ratio)
    assert summary["fault"]["faulty_pair_contact_ratio"] == pytest.approx(
        2 - GEARSET.sun_planet_contact_ratio
    )
    assert summary["eccentricity"]["mean_stiffness_per_center_distance"] < 0
    constant = stiffness_summary(
        GEARSET,
        StiffnessOptions(method="constant", constant_sun_planet=5e8, constant_ring_planet=6e8),
    )
    assert constant["sun_planet"]["mean"] == 5e8
    json.dumps(constant)


def test_bad_arguments_echo_the_value():
    with pytest.raises(ValueError, match="planet_ring"):
        pair_stiffness(GEARSET, "planet_ring")
    with pytest.raises(ValueError, match="n_points=3"):
        pair_stiffness(GEARSET, "sun_planet", n_points=3)
    with pytest.raises(ValueError, match="ring_planet"):
        pair_stiffness(GEARSET, "ring_planet", faulty_sun_tooth=SunToothFault())
    with pytest.raises(ValueError, match="nowhere"):
        pair_stiffness(GEARSET, "sun_planet", root="nowhere")
