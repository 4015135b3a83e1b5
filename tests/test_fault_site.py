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


def test_identify_fits_a_planet_fault_at_the_planet_over_its_own_period():
    recording = planetias.record(
        planetias.load_scenario("paper/planet_fault", QUIET_ENCODER), seed=31
    )
    fit = planetias.identify(recording, "paper/healthy")
    doc = fit.to_dict()
    assert fit.verdict == "localized fault"
    assert doc["fault_location"] == "planet"
    assert doc["fault_gear"] == "planet"
    assert doc["identification_notes"]["planet_candidates"].startswith("fitted")
    loss = doc["tooth_stiffness_loss"]
    assert abs(loss["value"] - 0.3) < 0.03
    assert loss["ci95"][0] <= 0.3 <= loss["ci95"][1]
    assert doc["fault_tooth"] == 5  # the shipped planet's tooth, counted on its own planet
    # identical, equally spaced planets: which one cannot be told, and it is said
    assert doc["fault_planet"] is None and "cannot tell" in doc["fault_planet_note"]
    assert doc["locations"]["planet"]["impulsive"] is True


def test_identify_withholds_the_sun_models_numbers_where_only_the_chains_see_the_planet():
    recording = planetias.record(
        planetias.load_scenario("paper/planet_fault", QUIET_ENCODER), seed=31
    )
    fit = planetias.identify(recording, "paper/healthy", fault_gears=["sun", "ring"])
    doc = fit.to_dict()
    assert fit.verdict == "localized fault"
    assert doc["fault_location"] == "planet"
    assert doc["tooth_stiffness_loss"]["value"] is None
    assert doc["fault_tooth"] is None
    assert "tooth_stiffness_loss" in doc["sun_model_fit"]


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
