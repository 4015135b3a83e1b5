"""A sun tooth nearly broken off (estimation/severe_faults.py, model/contact_floor.py).

The recording is ``planetias record``'s (CVODES at the scenario's tolerances, its own line
crossings, the scenario's encoder noise and jitter), the fit the collocation's, through the
public ``record`` and ``identify``. Before the contact floor a loss above 0.94 made the
model's mesh stiffness negative and the prediction NaN; before the severe starts the tooth
screen, linearised at zero loss, sent the fit to the wrong tooth (a loss of 0.21 for 0.99,
measured). The loss here, 0.993 on tooth 4, fails without the severe starts; 0.985 on tooth 11
was still found from the screen (both measured).
"""

import pytest

import planetias

pytestmark = pytest.mark.slow

LOSS, TOOTH = 0.993, 4


def test_a_tooth_nearly_broken_off_is_found_at_its_tooth_and_loss():
    over = {
        "simulation.carrier_revolutions": 10,
        "condition.sun_fault.stiffness_loss": LOSS,
        "condition.sun_fault.tooth": TOOTH,
        "encoder.ias_noise_rad_per_s": 0.0015,
        "encoder.timing_jitter_ns": 20,
    }
    recording = planetias.record(planetias.load_scenario("paper/sun_fault", over), seed=17)
    doc = planetias.identify(recording, "paper/healthy").to_dict()
    assert doc["verdict"] == "localized fault"
    assert doc["fault_location"] == "sun"
    assert doc["adequacy"]["adequate"]
    loss = doc["tooth_stiffness_loss"]
    assert abs(loss["value"] - LOSS) < 0.03
    low, high = loss["ci95"]
    assert low <= LOSS <= high
    # three identical planets meshing in phase: teeth Z_s/N = 7 apart are one fault
    assert doc["fault_tooth"] % 7 == TOOTH % 7
