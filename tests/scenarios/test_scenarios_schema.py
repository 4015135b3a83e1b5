"""Schema, strict YAML and ``--set`` overrides at the API level."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from planetias.scenarios.errors import ScenarioError
from planetias.scenarios.loader import (
    SCENARIO_DIR,
    EncoderSettings,
    Scenario,
    load_scenario,
    scenario_from_dict,
)
from planetias.scenarios.overrides import apply_overrides, parse_override
from planetias.scenarios.schema import KEYS, SECTIONS, describe_keys, to_si
from planetias.scenarios.validation import validate_document
from planetias.scenarios.yamlio import load_yaml_file, load_yaml_text

HEALTHY = load_yaml_file(SCENARIO_DIR / "paper" / "healthy.yaml")

MINIMAL = {
    "schema_version": 1,
    "gearset": {
        "planets": 3,
        "teeth": {"sun": 21, "planet": 31, "ring": 84},
        "module_mm": 1.5,
        "pressure_angle_deg": 20,
        "face_width_mm": 20,
        "masses_kg": {"sun": 2.12, "planet": 0.32, "ring": 0.58, "carrier": 4.79},
    },
    "shafts": {
        "sun": {"diameter_mm": 20, "length_mm": 150},
        "ring": {"torsional_stiffness_Nm_per_rad": "rigid"},
        "carrier": {"torsional_stiffness_Nm_per_rad": 4e4},
    },
    "model": {"torque_balance": "paper", "planet_pin_stiffness_N_per_m": 1e8},
    "operating": {"input_speed_rpm": 900, "load_torque_Nm": 75},
    "simulation": {"integrator": "cvodes", "carrier_revolutions": 5},
    "encoder": {"ppr": 2500},
}

FIXED_KEYS = [
    "gearset.planets",
    "gearset.teeth.sun",
    "gearset.teeth.planet",
    "gearset.teeth.ring",
    "gearset.module_mm",
    "gearset.pressure_angle_deg",
    "gearset.face_width_mm",
    "gearset.masses_kg.sun",
    "gearset.masses_kg.planet",
    "gearset.masses_kg.ring",
    "gearset.masses_kg.carrier",
    "operating.input_speed_rpm",
    "operating.load_torque_Nm",
    "condition.sun_fault.stiffness_loss",
    "condition.sun_eccentricity.depth",
    "condition.sun_eccentricity.phase_deg",
    "model.torque_balance",
    "simulation.integrator",
    "simulation.carrier_revolutions",
    "encoder.ppr",
]


def test_fixed_key_names_exist():
    assert set(FIXED_KEYS) <= set(KEYS)
    for path in KEYS:
        assert path.rpartition(".")[0] in SECTIONS


def test_minimal_dict_takes_the_defaults():
    s = scenario_from_dict(MINIMAL)
    assert isinstance(s, Scenario)
    assert s.source == "<dict>" and s.name == "scenario"
    p = s.parameters
    assert p.condition.label == "healthy"
    assert p.damping.mesh == 0.05 and p.damping.torsional == 0.02
    assert p.stiffness.method == "potential_energy"
    assert p.shafts.ring.clamped and p.shafts.carrier.stiffness == 4e4
    assert s.encoder == EncoderSettings(ppr=2500)
    assert s.document["condition"] == {}
    assert s.document["gearset"]["center_distance_mm"] is None
    assert s.document["gearset"]["material"] == {"youngs_modulus_GPa": 210.0, "poisson_ratio": 0.28}
    assert MINIMAL["gearset"].get("material") is None  # input not modified


def test_si_conversions():
    assert to_si("gearset.module_mm", 1.5) == pytest.approx(1.5e-3)
    assert to_si("gearset.pressure_angle_deg", 180) == pytest.approx(math.pi)
    assert to_si("operating.input_speed_rpm", 60) == pytest.approx(2 * math.pi)
    assert to_si("encoder.counter_clock_MHz", 100) == pytest.approx(1e8)
    assert to_si("encoder.timing_jitter_ns", 5) == pytest.approx(5e-9)
    assert to_si("shafts.ring.torsional_stiffness_Nm_per_rad", "rigid") == math.inf
    s = scenario_from_dict(
        MINIMAL,
        overrides=[
            "encoder.counter_clock_MHz=80",
            "encoder.line_error_urad_rms=20",
            "condition.sun_eccentricity.phase_deg=90",
            "condition.sun_eccentricity.depth=0.1",
        ],
    )
    assert s.encoder.counter_clock_Hz == pytest.approx(8e7)
    assert s.encoder.line_error_rms_rad == pytest.approx(2e-5)
    assert s.parameters.condition.sun_eccentricity.phase == pytest.approx(math.pi / 2)


@pytest.mark.parametrize(
    ("text", "key", "value"),
    [
        ("condition.sun_fault.stiffness_loss=0.2", "condition.sun_fault.stiffness_loss", 0.2),
        ("simulation.jit=true", "simulation.jit", True),
        ("gearset.center_distance_mm=null", "gearset.center_distance_mm", None),
        ("model.planet_pin_stiffness_N_per_m=5e8", "model.planet_pin_stiffness_N_per_m", 5e8),
        ("gearset.teeth.sun = 24", "gearset.teeth.sun", 24),
        ("name=my run", "name", "my run"),
        ("condition={}", "condition", {}),
    ],
)
def test_override_values_are_parsed_as_yaml(text, key, value):
    assert parse_override(text) == (key, value)


def test_overrides_create_sections_and_leave_the_input_alone():
    original = copy.deepcopy(HEALTHY)
    changed = apply_overrides(HEALTHY, ["condition.sun_fault.stiffness_loss=0.2"])
    assert HEALTHY == original
    assert changed["condition"] == {"sun_fault": {"stiffness_loss": 0.2}}
    s = scenario_from_dict(changed)
    assert s.parameters.condition.sun_fault.stiffness_loss == 0.2
    assert s.parameters.condition.sun_fault.kind == "uniform"
    s = load_scenario("paper/healthy", overrides=["condition.sun_eccentricity.depth=0.05"])
    assert s.condition_label == "eccentricity"


def test_section_overrides_replace_the_section():
    s = load_scenario(
        "paper/sun_fault_eccentricity",
        overrides=["shafts.sun={torsional_stiffness_Nm_per_rad: 1e4}", "condition=null"],
    )
    assert s.parameters.shafts.sun.stiffness == 1e4 and s.parameters.shafts.sun.diameter is None
    assert s.condition_label == "healthy"
    assert load_scenario("paper/sun_fault", overrides=["condition={}"]).condition_label == "healthy"
    s = load_scenario(
        "paper/healthy", overrides=["shafts.sun.torsional_stiffness_Nm_per_rad=rigid"]
    )
    assert s.parameters.shafts.sun.clamped
    with pytest.raises(ScenarioError, match=r"missing required key: shafts\.ring\.length_mm"):
        load_scenario("paper/healthy", overrides=["shafts.ring.diameter_mm=200"])


def test_later_override_wins_and_is_recorded():
    s = load_scenario("paper/healthy", overrides=["encoder.ppr=1000", "encoder.ppr=500"])
    assert s.encoder.ppr == 500 and s.simulation.samples_per_revolution == 500
    assert s.overrides == ("encoder.ppr=1000", "encoder.ppr=500")
    t = s.with_overrides(["encoder.ppr=720"])
    assert t.encoder.ppr == 720 and t.parameters == s.parameters


def test_strict_yaml():
    assert load_yaml_text("k: 5e8") == {"k": 5e8}
    assert load_yaml_text("k: -1.5E-3") == {"k": -1.5e-3}
    assert load_yaml_text("k: 1.0e7") == {"k": 1e7}
    assert load_yaml_text("k: 12") == {"k": 12}
    assert load_yaml_text("k: e8") == {"k": "e8"}
    with pytest.raises(ScenarioError, match=r"^x:2:1: .*found duplicate key 'a'"):
        load_yaml_text("a: 1\na: 2\n", "x")
    with pytest.raises(ScenarioError, match="unsupported YAML tag"):
        load_yaml_text("a: !!python/name:os.system\n")


def test_thickness_fault_needs_its_reduction_not_a_loss():
    with pytest.raises(ScenarioError, match=r"condition\.sun_fault\.thickness_reduction_mm"):
        load_scenario("paper/sun_fault", overrides=["condition.sun_fault.kind=thickness"])
    s = load_scenario(
        "paper/sun_fault",
        overrides=[
            "condition.sun_fault={kind: thickness, thickness_reduction_mm: 0.5}",
        ],
    )
    assert s.parameters.condition.sun_fault.stiffness_loss is None
    assert s.parameters.condition.sun_fault.thickness_reduction == pytest.approx(5e-4)


def test_constant_mesh_stiffness_needs_its_values():
    with pytest.raises(ScenarioError, match=r"missing required keys: mesh_stiffness\.constant"):
        load_scenario("paper/healthy", overrides=["mesh_stiffness.method=constant"])


def test_geometric_eccentricity_needs_an_offset():
    with pytest.raises(ScenarioError, match="eccentricity_um"):
        load_scenario(
            "paper/sun_eccentricity", overrides=["condition.sun_eccentricity.model=geometric"]
        )


def test_validated_document_is_complete_and_stable():
    document = validate_document(HEALTHY, "healthy")
    assert document == validate_document(document, "again")
    assert "condition" in document and document["condition"] == {}


def test_describe_keys_covers_every_key():
    rows = describe_keys()
    assert [r["key"] for r in rows] == list(KEYS)
    assert all(r["doc"] for r in rows)


def test_encoder_settings_validate():
    with pytest.raises(ValueError, match="ppr"):
        EncoderSettings(ppr=8)
    with pytest.raises(ValueError, match="counter_clock_Hz"):
        EncoderSettings(counter_clock_Hz=0.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        EncoderSettings().ppr = 3  # type: ignore[misc]


def test_scenario_is_frozen_and_hashable():
    s = load_scenario("paper/healthy")
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.name = "x"  # type: ignore[misc]
    assert hash(s) == hash(load_scenario("paper/healthy"))


def test_a_fault_whose_loss_comes_from_the_geometry_is_a_fault():
    """A thickness reduction without a stiffness_loss (derived from the geometry) was
    labelled 'healthy' in summary.json and in the recording's truth file."""
    thick = [
        "condition.sun_fault={kind: thickness, stiffness_loss: null, thickness_reduction_mm: 0.5}"
    ]
    assert load_scenario("paper/healthy", overrides=thick).condition_label == "localized fault"
    spall = [
        "condition.sun_fault={kind: spall, stiffness_loss: null, spall_depth_mm: 0.2, "
        "spall_width_mm: 3, spall_length_mm: 1}"
    ]
    both = [*spall, "condition.sun_eccentricity.depth=0.1"]
    assert load_scenario("paper/healthy", overrides=both).condition_label == "both"
    none = [
        "condition.sun_fault={kind: thickness, stiffness_loss: null, thickness_reduction_mm: 0}"
    ]
    assert load_scenario("paper/healthy", overrides=none).condition_label == "healthy"


def test_per_planet_lists_need_one_entry_per_planet_and_echo_the_bad_value():
    s = load_scenario(
        "paper/healthy",
        overrides=[
            "gearset.planet_position_error_deg=[0.03, 0, -0.02]",
            "gearset.mesh_phase_error_cycles=[0, 0.1, 0]",
            "model.planet_pin_stiffnesses_N_per_m=[3e6, 3.3e6, 2.7e6]",
        ],
    )
    g = s.parameters.gearset
    np.testing.assert_allclose(
        g.planet_angles - np.radians([0.0, 120.0, 240.0]), np.radians([0.03, 0, -0.02])
    )
    assert s.parameters.shafts.pin_stiffness(2) == 2.7e6
    short = ["gearset.planet_position_error_deg=[0.03, 0]"]
    with pytest.raises(
        ScenarioError, match=r"\[0\.03, 0\.0\] has 2 entries, needs one per planet \(3\)"
    ):
        load_scenario("paper/healthy", overrides=short)
    with pytest.raises(ScenarioError, match=r"= \[3000000.0, \"x\", 1\].*list of numbers") as error:
        load_scenario(
            "paper/healthy", overrides=['model.planet_pin_stiffnesses_N_per_m=[3e6, "x", 1]']
        )
    assert "\n" not in str(error.value)
    translational = [  # the planet bearings of the Lin-Parker model
        "model.dofs=translational_torsional",
        "model.planet_pin_stiffnesses_N_per_m=[1e8, 2e8, 3e8]",
    ]
    p = load_scenario("paper/healthy", overrides=translational).parameters
    assert [p.shafts.pin_stiffness(i) for i in range(3)] == [1e8, 2e8, 3e8]
