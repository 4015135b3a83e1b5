"""Teeth an asymmetric carrier tells apart (docs/validation.md 10.7).

On identical, equally spaced planets a sun tooth and the teeth ``Z_s/N`` from it are one fault
in the carrier IAS, and a ring tooth one of a class of ``Z_r/N``; the realistic set's planets
sit a few hundredths of a degree off their nominal positions, which parts them. Fitting a
tooth's stand-in there leaves a misfit the eccentricity candidates absorb. Found by
``benchmarks/identify_fault_gears.py --family realistic``: a sun tooth 11 read ``both`` with a
0.4 um offset (tooth 4 fitted, 1.37 times the noise), a ring tooth 79 beside a 21 um offset
``inconclusive`` (tooth 51 of its class kept beside the eccentricity, 3.35 times the noise).

The recordings are the simulator's (``planetias.record``, CVODES), the teeth outside the
representatives' range, the values nobody's tuning; the encoder's line pattern is left out
(a calibrated encoder: docs/validation.md section 8).
"""

from __future__ import annotations

import pytest

import planetias
from planetias.scenarios.loader import load_scenario

pytestmark = pytest.mark.slow


def _identify(tmp_path, overrides):
    scenario = load_scenario(
        "realistic/healthy",
        overrides=[
            "simulation.carrier_revolutions=6",
            "encoder.line_error_urad_rms=0",
            "encoder.ias_noise_rad_per_s=0.001",
            *overrides,
        ],
    )
    path = tmp_path / "rec.npz"
    planetias.record(scenario).save(path)
    return planetias.identify(path, "realistic/healthy").to_dict()


def test_a_sun_tooth_outside_the_representatives_is_found_and_no_offset_invented(tmp_path):
    loss = 0.196
    doc = _identify(
        tmp_path,
        [
            "condition.sun_fault.stiffness_loss=0.196",
            "condition.sun_fault.tooth=11",
            "encoder.seed=101",
        ],
    )
    assert doc["verdict"] == "localized fault", doc["adequacy"]["message"]
    assert doc["fault_location"] == "sun"
    assert doc["fault_tooth"] == 11  # not 4 or 18, its equivalents on identical planets
    estimate = doc["tooth_stiffness_loss"]
    assert abs(estimate["value"] - loss) < 0.02
    low, high = estimate["ci95"]
    assert low <= loss <= high
    assert doc["adequacy"]["residual_over_noise"] < 1.25


def test_a_ring_tooth_beside_an_offset_keeps_its_own_tooth_of_the_class(tmp_path):
    loss = 0.371
    doc = _identify(
        tmp_path,
        [
            "condition.ring_fault.stiffness_loss=0.371",
            "condition.ring_fault.tooth=79",
            "condition.sun_eccentricity.model=transmission_error",
            "condition.sun_eccentricity.eccentricity_um=21.4",
            "condition.sun_eccentricity.phase_deg=58.6",
            "encoder.seed=101",
        ],
    )
    assert doc["verdict"] == "both", doc["adequacy"]["message"]
    assert doc["fault_location"] == "ring"
    assert doc["fault_tooth"] == 79  # not 23 or 51 of its class
    assert abs(doc["tooth_stiffness_loss"]["value"] - loss) < 0.02
    assert abs(doc["eccentricity_offset_um"]["value"] - 21.4) < 3.0
    assert abs((doc["eccentricity_phase_deg"]["value"] - 58.6 + 180.0) % 360.0 - 180.0) < 5.0
