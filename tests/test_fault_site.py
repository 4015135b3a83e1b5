"""identify names the gear: a planet's and a ring's tooth fault are not read as the sun's
(planetias/fault_site.py). Recordings by the recorder (CVODES, the encoder's artefacts), the
fit against the healthy scenario."""

import pytest

import planetias

pytestmark = pytest.mark.slow

QUIET_ENCODER = {
    "simulation.carrier_revolutions": 10,
    "encoder.ias_noise_rad_per_s": 0.0005,
    "encoder.timing_jitter_ns": 2,
}


def test_identify_names_a_planet_fault_and_withholds_the_sun_models_numbers():
    recording = planetias.record(
        planetias.load_scenario("paper/planet_fault", QUIET_ENCODER), seed=31
    )
    fit = planetias.identify(recording, "paper/healthy")
    doc = fit.to_dict()
    assert fit.verdict == "localized fault"
    assert doc["fault_location"] == "planet"
    # the sun-fault model's numbers are not estimates of another gear's fault (a sun fault
    # keeps its own: tests/estimation/test_identify_command.py)
    assert doc["tooth_stiffness_loss"]["value"] is None
    assert doc["fault_tooth"] is None
    assert "tooth_stiffness_loss" in doc["sun_model_fit"]
    assert doc["locations"]["planet"]["impulsive"] is True


def test_identify_fits_a_ring_fault_at_the_ring_and_keeps_its_estimates():
    recording = planetias.record(
        planetias.load_scenario("paper/ring_fault", QUIET_ENCODER), seed=31
    )
    fit = planetias.identify(recording, "paper/healthy")
    doc = fit.to_dict()
    assert fit.verdict == "localized fault"
    assert doc["fault_location"] == "ring"
    assert doc["fault_gear"] == "ring"
    assert doc["best_candidate"] == "ring fault"
    loss = doc["tooth_stiffness_loss"]
    assert abs(loss["value"] - 0.3) < 0.03
    assert loss["ci95"][0] <= 0.3 <= loss["ci95"][1]
    assert doc["fault_tooth"] % 28 == 10  # the shipped ring tooth, modulo Zr/N
    assert "sun_model_fit" not in doc
    assert doc["locations"]["ring"]["impulsive"] is True
