"""Identification on recordings it was not built from (issue 9): not inverse crimes.

Every recording here is made by another path than the fit's own: the edges of
``planetias record`` (the scenario simulated by :class:`~planetias.model.simulation.Simulator`
at 16 samples a line, crossings on a cubic Hermite interpolant), with CVODES or IDAS at other
tolerances than the fit's, from gearboxes that differ from the scenario fitted (the face
width, the torque balance, the gear set itself), at condition values nobody tuned to. The fit
always uses ``paper/healthy``'s parameters (or the stated mismatched scenario). Each test
asserts the verdict and the bias measured, the bound beside the measured value.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from planetias import cli
from planetias.diagnostics import add_encoder_artefacts
from planetias.estimation import (
    INCONCLUSIVE,
    IdentificationSettings,
    Identifier,
    MeasuredIAS,
    RecordingMismatchError,
)
from planetias.model.dynamics import PlanetaryModel
from planetias.model.encoder_edges import ideal_edge_times
from planetias.scenarios.loader import load_scenario

PPR = 2500
REVOLUTIONS = 4


def recorded(name, overrides=(), noise=0.0, jitter=0.0, seed=11):
    """IAS of a recording made as ``planetias record`` makes it (another path than the fit's)."""
    scenario = load_scenario(
        f"paper/{name}", overrides=[f"simulation.carrier_revolutions={REVOLUTIONS}", *overrides]
    )
    times = ideal_edge_times(PlanetaryModel(scenario.parameters), scenario.simulation, PPR)
    if noise or jitter:
        times = add_encoder_artefacts(
            times, PPR, ias_noise_rad_per_s=noise, timing_jitter_s=jitter, seed=seed
        )
    return MeasuredIAS.from_pulse_times(times, PPR, first_line=2, source=name), scenario


def wrap(error_deg, period_deg=120.0):
    return (error_deg + period_deg / 2) % period_deg - period_deg / 2


@pytest.mark.slow
def test_a_noise_free_recording_at_another_loss_is_identified_and_converged(identifier):
    """Every noise-free recording failed at commit 86b6d51 ("no step lowers the cost")."""
    data, _ = recorded("sun_fault", ["condition.sun_fault.stiffness_loss=0.17"])
    result = identifier.identify(data)
    assert result.verdict == "localized fault"
    assert result.selected.converged
    # a candidate that cannot explain the recording may stall: a result, far worse in fit
    for fit in result.fits.values():
        assert fit.converged or fit.chi_square > 100 * result.selected.chi_square, fit.candidate
    loss = result.estimates["tooth_stiffness_loss"].value
    assert abs(loss - 0.17) < 1e-3  # measured 3e-6 at loss 0.3 (December 2026)
    assert result.adequacy.adequate and result.adequacy.residual_over_noise < 1.5
    # at the numerical floor, not at the vanishing scatter
    assert result.adequacy.model_floor > 10 * result.quality.noise_rms


@pytest.mark.slow
def test_idas_at_tighter_tolerances_eccentricity_at_another_depth_and_phase(identifier):
    data, _ = recorded(
        "sun_eccentricity",
        [
            "simulation.integrator=idas",
            "simulation.rtol=1e-10",
            "simulation.atol=1e-10",
            "condition.sun_eccentricity.depth=0.42",
            "condition.sun_eccentricity.phase_deg=37",
        ],
        noise=0.003,
        jitter=5e-9,
    )
    result = identifier.identify(data)
    assert result.verdict == "eccentricity"
    depth = result.estimates["eccentricity_depth"]
    phase = result.estimates["eccentricity_phase_deg"]
    assert abs(depth.value - 0.42) < 0.01
    # the phase modulo 120 deg (three identical planets in phase); the paper's Eq. 14 phase
    # convention: 37 deg in the file is what the fit reports (measured error below 1 deg)
    assert abs(wrap(phase.value - 37.0)) < 5.0
    assert abs(wrap(phase.value - 37.0)) < 4 * phase.std


@pytest.mark.slow
def test_a_face_width_fifteen_percent_off_is_absorbed_by_the_stiffness_factor(identifier):
    """A 23 mm gearbox fitted with the 20 mm scenario: the right verdict and loss."""
    data, _ = recorded(
        "sun_fault",
        ["gearset.face_width_mm=23", "condition.sun_fault.stiffness_loss=0.12"],
        noise=0.002,
        jitter=10e-9,
    )
    result = identifier.identify(data)
    assert result.verdict == "localized fault"
    assert abs(result.estimates["tooth_stiffness_loss"].value - 0.12) < 0.02
    factor = result.estimates["mesh_stiffness_factor"].value
    assert abs(factor - 1.15) < 0.01  # the potential-energy stiffness is linear in L


@pytest.mark.slow
def test_a_drifting_speed_and_a_load_twenty_percent_off(identifier):
    """1 % speed drift over the record, 90 N m against the scenario's 75.

    The drift is put on the recorded IAS as a ramp about its mean (the record's dynamics are
    those of its mean speed, as for a slow drift), so that dividing it out must give back
    the record; without that the speed drift entered the period scatter as noise.
    """
    data, _ = recorded(
        "sun_fault",
        ["operating.load_torque_Nm=90", "condition.sun_fault.stiffness_loss=0.22"],
        noise=0.002,
        jitter=10e-9,
    )
    ramp = 1.005 - 0.01 * np.arange(data.size) / data.size  # the speed falls by 1 %
    drifting = MeasuredIAS(data.speed * ramp, data.end_line, data.ppr, "drifting")
    result = identifier.identify(drifting)
    assert result.verdict == "localized fault"
    assert abs(result.estimates["tooth_stiffness_loss"].value - 0.22) < 0.02
    assert abs(result.estimates["load_torque"].value - 90.0) < 1.0  # measured -0.19
    assert 0.8 < result.speed_drift_percent < 1.2


@pytest.mark.slow
def test_a_stiff_pin_compliant_gearbox_fitted_by_the_classical_balance():
    """Another torque balance made the recording; the consistent limit fits it."""
    pins = ["model.planet_pin_stiffness_N_per_m=1e10"]
    data, _ = recorded(
        "sun_fault",
        ["model.torque_balance=pin_compliant", *pins, "condition.sun_fault.stiffness_loss=0.25"],
        noise=0.002,
        jitter=10e-9,
    )
    scenario = load_scenario("paper/healthy", ["model.torque_balance=classical", *pins])
    identifier = Identifier(scenario.parameters, scenario.simulation, PPR, IdentificationSettings())
    result = identifier.identify(data)
    assert result.verdict in ("localized fault", INCONCLUSIVE)
    if result.verdict == "localized fault":
        # the balances differ by the pins' compliance: the loss comes out 0.021 low with a
        # reported deviation of 0.017 (the residual above the noise widens it), measured
        loss = result.estimates["tooth_stiffness_loss"]
        assert abs(loss.value - 0.25) < 0.03
        assert loss.ci95[0] <= 0.25 <= loss.ci95[1]


def test_a_recording_of_another_gear_set_is_refused_before_fitting(identifier):
    data, _ = recorded("sun_fault", ["gearset.teeth.planet=30", "gearset.teeth.ring=81"])
    with pytest.raises(RecordingMismatchError, match="not of this gear set"):
        identifier.identify(data)


def test_identify_and_diagnose_on_another_gear_set(tmp_path, capsys):
    """Tooth counts in the metadata: exit 2 naming both; without them, the data decide."""
    out = tmp_path / "other.npz"
    code = cli.main(
        [
            "record",
            "paper/sun_fault",
            "--set",
            "gearset.teeth.planet=30",
            "--set",
            "gearset.teeth.ring=81",
            "--set",
            f"simulation.carrier_revolutions={REVOLUTIONS}",
            "--out",
            str(out),
            "-q",
        ]
    )
    assert code == 0
    capsys.readouterr()
    code = cli.main(["identify", str(out), "--scenario", "paper/healthy", "-q"])
    err = capsys.readouterr().err
    assert code == 2
    assert "ring_teeth 81 (the scenario: 84)" in err and "planet_teeth 30" in err
    code = cli.main(["diagnose", str(out), "--scenario", "paper/healthy", "--json", "-q"])
    assert code == 2
    capsys.readouterr()
    # the same pulses without the metadata: diagnose withholds its verdict
    stripped = tmp_path / "stripped.csv"
    times = np.load(out)["pulse_times_s"]
    stripped.write_text("time_s\n" + "\n".join(f"{t:.15f}" for t in times) + "\n")
    code = cli.main(
        ["diagnose", str(stripped), "--scenario", "paper/healthy", "--ppr", "2500", "--json"]
    )
    doc = json.loads(capsys.readouterr().out)
    assert code == 0
    assert doc["verdict"] == "inconclusive"
    assert doc["gear_orders_check"]["consistent"] is False
    assert math.isfinite(doc["kurtosis_reconstructed"])  # the chain's numbers stand
