"""The fixed-step collocation and the affine form it discretises.

Tiers (DESIGN.md section 8):

* invariants: the Gauss-Legendre tableau's order conditions; the affine form reproduces the
  symbolic right-hand side; the numeric mesh stiffness is the symbolic one; the blocked
  scan is the sequential recursion; the stage velocities solve the stage equations as written;
* an independent reference: the periodic orbit's carrier IAS against the simulator's own
  record of it (CVODES at rtol 1e-10, 32 samples a line, Hermite crossings), and the Floquet
  multipliers against the CVODES monodromy;
* exactness of the derivatives: the orbit's sensitivities against central differences of the
  collocation itself, deterministic, so the comparison is to 1e-6 rather than the 8 % that
  differencing an adaptive integrator allowed.

The models hold every tooth fault (sun, planet, ring: ``fault_locations``), and the busy
parameter vector sets them all at once.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from planetias.estimation import MeasuredIAS, PeriodicPrediction
from planetias.model.affine_form import ANGLE, AffineForm, StiffnessDirection
from planetias.model.affine_scan import affine_scan
from planetias.model.collocation import GaussLegendre, LineCollocation
from planetias.model.dynamics import PARAMETER_INDEX, PlanetaryModel
from planetias.model.encoder_edges import FIRST_EDGE_LINE, ideal_edge_times
from planetias.model.faults import FAULT_LOCATIONS
from planetias.model.simulation import Simulator
from planetias.scenarios.loader import load_scenario

PPR = 2500


def model_of(name="paper/sun_fault", overrides=()):
    scenario = load_scenario(name, overrides=list(overrides))
    return PlanetaryModel(scenario.parameters, fault_locations=FAULT_LOCATIONS), scenario


@pytest.fixture(scope="module")
def fault_model():
    return model_of()


def busy_parameters(model):
    """Faults on the sun, planet 1 and the ring, Eq. 14's eccentricity and an offset at once:
    every term of the form active."""
    p = model.nominal_parameters.copy()
    p[PARAMETER_INDEX["stiffness_loss"]] = 0.27
    p[PARAMETER_INDEX["eccentricity_a"]] = 0.3
    p[PARAMETER_INDEX["eccentricity_b"]] = -0.2
    p[PARAMETER_INDEX["fault_tooth"]] = 3.0
    p[PARAMETER_INDEX["eccentricity_offset_a"]] = 12e-6
    p[PARAMETER_INDEX["eccentricity_offset_b"]] = -7e-6
    p[PARAMETER_INDEX["planet_fault_loss"]] = 0.22
    p[PARAMETER_INDEX["planet_fault_tooth"]] = 7.0
    p[PARAMETER_INDEX["planet_fault_planet"]] = 1.0
    p[PARAMETER_INDEX["ring_fault_loss"]] = 0.18
    p[PARAMETER_INDEX["ring_fault_tooth"]] = 11.0
    return p


@pytest.mark.parametrize("stages", [1, 2, 3, 5, 8])
def test_gauss_legendre_tableau_meets_its_order_conditions(stages):
    tab = GaussLegendre.of(stages)
    # B(2s): b . c^(k-1) = 1/k; C(s): a . c^(k-1) = c^k / k
    for k in range(1, 2 * stages + 1):
        assert tab.b @ tab.c ** (k - 1) == pytest.approx(1.0 / k, rel=1e-12)
    for k in range(1, stages + 1):
        np.testing.assert_allclose(tab.a @ tab.c ** (k - 1), tab.c**k / k, rtol=1e-12, atol=1e-14)
    # the stability function at infinity, 1 - b.a^-1.1, is (-1)^s
    assert 1.0 - tab.d.sum() == pytest.approx(tab.sign, abs=1e-12)
    with pytest.raises(ValueError, match="stages=9"):
        GaussLegendre.of(9)


@pytest.mark.parametrize(
    "overrides",
    [
        (),
        ("model.torque_balance=classical", "gearset.planet_position_error_deg=[0, 0.03, 0]"),
        ("model.torque_balance=pin_compliant",),
        ("model.dofs=translational_torsional",),
    ],
    ids=["paper", "classical-asymmetric", "pin_compliant", "translational"],
)
def test_the_affine_form_is_the_symbolic_right_hand_side(overrides):
    model, _ = model_of("paper/sun_fault", overrides)
    form = AffineForm(model)
    p = busy_parameters(model)
    rng = np.random.default_rng(2)
    phi = rng.uniform(0.0, 7.0, 40)
    x = rng.standard_normal((model.n_states, 40))
    expected = np.column_stack(
        [np.asarray(model.rhs(phi[j], x[:, j], p).full()).ravel() for j in range(phi.size)]
    )
    got = form.rhs(phi, x, p)
    assert np.max(np.abs(got - expected)) < 1e-12 * np.max(np.abs(expected))


def test_the_numeric_mesh_stiffness_is_the_models(fault_model):
    model, _ = fault_model
    p = busy_parameters(model)
    pick = PARAMETER_INDEX
    phi = np.random.default_rng(1).uniform(0.0, 7.0, 300)
    values = model.excitation.model_values_of(phi, p)

    def symbolic(angles, q):
        out = model.mesh_stiffness.map(angles.size)(angles[None, :], q)
        return np.vstack([np.asarray(v.full()) for v in out])

    reference = symbolic(phi, p)
    assert np.max(np.abs(values.k - reference)) < 1e-12 * np.max(np.abs(reference))
    # linear in each loss and in (a, b): a central difference is exact up to rounding
    for name, derivative in (
        ("stiffness_loss", values.d_loss),
        ("eccentricity_a", values.d_ecc_a),
        ("eccentricity_b", values.d_ecc_b),
        ("planet_fault_loss", values.d_planet_loss),
        ("ring_fault_loss", values.d_ring_loss),
    ):
        up, down = p.copy(), p.copy()
        up[pick[name]] += 1e-3
        down[pick[name]] -= 1e-3
        numeric = (symbolic(phi, up) - symbolic(phi, down)) / 2e-3
        assert np.max(np.abs(numeric - derivative)) < 1e-8 * np.max(np.abs(derivative)), name
    h = 1e-6
    numeric = (symbolic(phi + h, p) - symbolic(phi - h, p)) / (2 * h)
    assert np.max(np.abs(numeric - values.d_phi)) < 1e-6 * np.max(np.abs(values.d_phi))


@pytest.mark.parametrize("count", [1, 2, 5, 37, 401])
def test_the_blocked_scan_is_the_sequential_recursion(count):
    rng = np.random.default_rng(3)
    n = 4
    matrices = 0.5 * rng.standard_normal((count, n, n))
    offsets = rng.standard_normal((count, n, 2))
    products, values = affine_scan(matrices, offsets)
    given, again = affine_scan(matrices, offsets, products)
    assert given is products
    np.testing.assert_array_equal(again, values)
    assert products.shape == (count + 1, n, n) and values.shape == (count + 1, n, 2)
    p, z = np.eye(n), np.zeros((n, 2))
    for k in range(count):
        scale = max(1.0, np.max(np.abs(p)), np.max(np.abs(z)))
        np.testing.assert_allclose(products[k], p, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(values[k], z, rtol=0, atol=1e-12 * scale)
        p, z = matrices[k] @ p, matrices[k] @ z + offsets[k]
    np.testing.assert_allclose(values[-1], z, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(products[-1], p, rtol=1e-12, atol=1e-14)


def test_the_stage_equations_are_the_collocation_conditions_as_written(fault_model):
    """The stage velocities of every step solve the module notes' ``G Y_v = R``, ``G`` and
    ``R`` built here from the stiffness and velocity blocks as written (the step maps solve
    the cheaper ``M = a^-1 G`` form instead)."""
    model, _ = fault_model
    grid = LineCollocation(model, PPR, 12, substeps=2)
    maps = grid.step_maps(busy_parameters(model), grid_offset=0.37)
    tab, h, nq, s = grid.tableau, grid.h, grid.nq, grid.tableau.stages
    force = grid.form.forcing(maps.parts, maps.excitations, slice(nq, None))
    force = force.reshape(grid.steps, s, nq)
    a_kron = np.kron(tab.a, np.eye(nq))
    for t in range(grid.steps):
        stiff = maps.stiffness_block[t]  # (s, nq, nq)
        diagonal = np.zeros((s * nq, s * nq))
        for stage in range(s):
            diagonal[stage * nq : (stage + 1) * nq, stage * nq : (stage + 1) * nq] = stiff[stage]
        g = (
            np.eye(s * nq)
            - h * np.kron(tab.a, maps.velocity_block)
            - h * h * maps.alpha * a_kron @ diagonal @ a_kron
        )
        rhs = np.hstack(
            [
                np.tile(np.eye(nq), (s, 1)),
                h * a_kron @ stiff.reshape(s * nq, nq),
                h * (a_kron @ force[t].reshape(-1))[:, None],
            ]
        )
        expected = np.linalg.solve(g, rhs)
        ours = np.hstack([maps.u_map[t], maps.v_map[t], maps.w_map[t][:, None]])
        np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-12 * np.max(np.abs(expected)))


@pytest.mark.slow
def test_the_orbits_ias_against_the_simulators_own_record(fault_model):
    """Two independent computations of one model: CVODES at rtol 1e-10 with 32 samples a line
    and Hermite crossings against the collocation and the second-order crossings (6.4e-8 rad/s
    rms measured on paper/healthy, 5.5e-8 against CVODES at 1e-12 on paper/sun_fault)."""
    model, scenario = fault_model
    prediction = PeriodicPrediction(model, PPR)
    assert prediction.substeps == 2  # the resolution check's choice for the paper's set
    lines = prediction.lines
    settings = dataclasses.replace(
        scenario.simulation, carrier_revolutions=2 * lines / PPR, rtol=1e-10, atol=1e-10
    )
    times = ideal_edge_times(model, settings, PPR, oversample=32)
    data = MeasuredIAS.from_pulse_times(times, PPR, first_line=FIRST_EDGE_LINE)
    recorded = data.periodic_average(lines).mean
    predicted = prediction.ias(model.nominal_parameters)
    error = float(np.sqrt(np.mean((recorded - predicted) ** 2)))
    assert error < 3e-7, error
    assert np.std(predicted) > 1e4 * error  # the fluctuation itself: 0.043 rad/s


def test_floquet_multipliers_against_the_cvodes_monodromy():
    model, scenario = model_of("paper/healthy")
    collocation = LineCollocation(model, PPR, 625, substeps=2)
    ours = collocation.periodic(model.nominal_parameters).multipliers
    theirs = Simulator(model, scenario.simulation).floquet_multipliers().floquet_multipliers
    largest = float(np.max(np.abs(theirs)))
    assert np.max(np.abs(ours)) == pytest.approx(largest, rel=1e-3)
    assert np.max(np.abs(ours)) < 1.0


DIRECTIONS = (
    "stiffness_loss",
    "eccentricity_a",
    "eccentricity_b",
    "input_speed",
    "load_torque",
    "mesh_damping_ratio",
    "mesh_stiffness_factor",
    "eccentricity_offset_a",
    "eccentricity_offset_b",
    "planet_fault_loss",
    "ring_fault_loss",
    ANGLE,
)


@pytest.mark.parametrize("with_offset", [True, False], ids=["offset", "no offset"])
def test_orbit_sensitivities_against_central_differences_of_the_collocation(
    fault_model, with_offset
):
    """Exact to 1e-6 of each column (measured 1e-9 to 4.5e-7: the central difference's own
    error); without an offset the errors' derivatives are computed on demand.

    The relative step 1e-5 balances the difference's truncation (as h^2: the speed's 4.5e-7
    at 1e-5) against its rounding (as 1/h: with the planet's and ring's faults in the vector
    the damping's reached 1.4e-6 at a step of 1e-6, and 9.6e-8 at 1e-5)."""
    model, _ = fault_model
    collocation = LineCollocation(model, PPR, 625, substeps=1)
    p = busy_parameters(model)
    if not with_offset:
        p[PARAMETER_INDEX["eccentricity_offset_a"]] = 0.0
        p[PARAMETER_INDEX["eccentricity_offset_b"]] = 0.0
    offset = -3e-5
    solution = collocation.periodic(p, offset)
    exact = collocation.sensitivities(solution, list(DIRECTIONS))
    for i, name in enumerate(DIRECTIONS):
        if name == ANGLE:
            h = 1e-7
            up = collocation.periodic(p, offset + h).states
            down = collocation.periodic(p, offset - h).states
        else:
            j = PARAMETER_INDEX[name]
            h = 1e-5 * max(abs(p[j]), 1e-6 if "offset" in name else 1e-3)
            q_up, q_down = p.copy(), p.copy()
            q_up[j] += h
            q_down[j] -= h
            up = collocation.periodic(q_up, offset).states
            down = collocation.periodic(q_down, offset).states
        numeric = (up - down) / (2 * h)
        error = np.max(np.abs(numeric - exact[i])) / np.max(np.abs(numeric))
        assert error < 1e-6, (name, error)


def test_a_tooth_s_loss_direction_is_the_loss_derivative_with_that_tooth(fault_model):
    """At no loss every tooth shares the orbit; the direction of a loss at tooth 5 is the
    derivative of the model whose fault sits there (how teeth are scored)."""
    model, _ = fault_model
    collocation = LineCollocation(model, PPR, 625, substeps=1)
    p = busy_parameters(model)
    p[PARAMETER_INDEX["stiffness_loss"]] = 0.0
    tooth = StiffnessDirection(
        "loss at tooth 5",
        lambda phi: model.excitation.model_values(phi, 0.0, 0.3, -0.2, 5.0).d_loss,
    )
    exact = collocation.sensitivities(collocation.periodic(p), [tooth])[0]
    q_up, q_down = p.copy(), p.copy()
    for q, loss in ((q_up, 1e-4), (q_down, -1e-4)):
        q[PARAMETER_INDEX["fault_tooth"]] = 5.0
        q[PARAMETER_INDEX["stiffness_loss"]] = loss
    numeric = (collocation.periodic(q_up).states - collocation.periodic(q_down).states) / 2e-4
    assert np.max(np.abs(numeric - exact)) < 1e-6 * np.max(np.abs(numeric))


@pytest.mark.parametrize(
    ("loss", "derivative", "where"),
    [
        (
            "planet_fault_loss",
            "d_planet_loss",
            {"planet_fault_tooth": 12.0, "planet_fault_planet": 2.0},
        ),
        ("ring_fault_loss", "d_ring_loss", {"ring_fault_tooth": 40.0}),
    ],
    ids=["planet 2 tooth 12", "ring tooth 40"],
)
def test_a_planet_or_ring_tooth_s_loss_direction_is_its_loss_derivative(
    fault_model, loss, derivative, where
):
    """The same for a planet's tooth (and which planet) and a ring tooth: the direction built
    from ``model_values`` at that tooth is the derivative of the model whose fault sits
    there, so the candidates' teeth can be scored without a fit each."""
    model, _ = fault_model
    collocation = LineCollocation(model, PPR, 625, substeps=1)
    p = busy_parameters(model)
    p[PARAMETER_INDEX[loss]] = 0.0
    q = p.copy()
    for name, value in where.items():
        q[PARAMETER_INDEX[name]] = value
    direction = StiffnessDirection(
        f"{loss} at {where}",
        lambda phi: getattr(model.excitation.model_values_of(phi, q), derivative),
    )
    exact = collocation.sensitivities(collocation.periodic(p), [direction])[0]
    q_up, q_down = q.copy(), q.copy()
    q_up[PARAMETER_INDEX[loss]] = 1e-4
    q_down[PARAMETER_INDEX[loss]] = -1e-4
    numeric = (collocation.periodic(q_up).states - collocation.periodic(q_down).states) / 2e-4
    assert np.max(np.abs(numeric - exact)) < 1e-6 * np.max(np.abs(numeric))


def test_the_prediction_is_smooth_in_the_parameters(fault_model):
    """Two evaluations 1e-8 apart differ by what the Jacobian predicts, not by noise.

    What is left is rounding, the same whatever the step: 2.6e-13 to 6.4e-13 rad/s of a
    19 rad/s IAS at relative steps 1e-9, 1e-8 and 1e-7 (measured on an AMD EPYC, December
    2026), at most 3e-4 of a change of 1.3e-9 to 8e-9 here. At a step of 1e-9 that rounding is
    up to 3.1e-3 of the change (4.7e-4 for the loss on an earlier machine), so the step is
    1e-8. An adaptive integrator's step pattern moved the prediction by about 5e-7
    rad/s, 60 to 400 times the change itself."""
    model, _ = fault_model
    prediction = PeriodicPrediction(model, PPR, substeps=1)
    p = busy_parameters(model)
    names = ["stiffness_loss", "load_torque", "encoder_offset"]
    _, jacobian = prediction.jacobian(p, 1e-5, names)
    base = prediction.ias(p, 1e-5)
    for i, name in enumerate(names):
        q, offset = p.copy(), 1e-5
        if name == "encoder_offset":
            step = 1e-8 * 2.5e-3
            offset += step
        else:
            step = 1e-8 * max(1.0, abs(p[PARAMETER_INDEX[name]]))
            q[PARAMETER_INDEX[name]] += step
        change = prediction.ias(q, offset) - base
        linear = jacobian[:, i] * step
        assert np.max(np.abs(change - linear)) < 2e-3 * np.max(np.abs(linear)), name
    assert math.isfinite(float(np.sum(base)))
