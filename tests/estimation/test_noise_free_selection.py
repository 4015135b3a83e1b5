"""A noise-free recording's residual is the simulator's own error: a candidate's further
unknowns that lower it are not the gearbox's (estimation/floor_selection.py). The recording
is ``planetias record``'s (CVODES at the scenario's tolerances, its own line crossings), the
fit the collocation's, through the public ``identify``."""

import pytest

import planetias

pytestmark = pytest.mark.slow


def test_a_noise_free_severe_fault_is_not_given_an_eccentricity_of_the_simulator_s_error():
    """At a loss of 0.8 the eccentricity's two unknowns lowered chi-square against the
    nominal floor from 198.6 to 118.8, past BIC's penalty: ``both`` with a depth of 2.8e-4
    (measured before the rule). The fault alone leaves less than the floor at its own
    parameters, and is kept, with the reason said."""
    over = {"simulation.carrier_revolutions": 10, "condition.sun_fault.stiffness_loss": 0.8}
    recording = planetias.record(planetias.load_scenario("paper/sun_fault", over), seed=3)
    doc = planetias.identify(recording, "paper/healthy").to_dict()
    assert doc["noise_rms"] < 1e-9  # noise-free: the floor, not noise, weighs the residual
    assert doc["verdict"] == "localized fault"
    assert doc["fault_location"] == "sun"
    assert "localized fault kept over both" in doc["identification_notes"]["floor_selection"]
    assert abs(doc["tooth_stiffness_loss"]["value"] - 0.8) < 1e-3
    assert doc["adequacy"]["adequate"]
    # the report's evidence agrees with the verdict: 'both' has the lowest BIC, but does not
    # read 'selected' beside a verdict it is not
    strengths = {e["candidate"]: e["strength"] for e in doc["evidence"]}
    assert strengths["both"].startswith("lowest criterion, not kept")
    assert strengths["localized fault"].startswith("kept over both")
    assert "selected" not in strengths.values()
