"""Every kind of bad scenario gives one line on stderr, exit code 2, and no traceback."""

from __future__ import annotations

import re

import pytest

from planetias.cli import main
from planetias.scenarios.errors import ScenarioError
from planetias.scenarios.loader import SCENARIO_DIR, load_scenario, scenario_from_dict
from planetias.scenarios.yamlio import load_yaml_file

HEALTHY = (SCENARIO_DIR / "paper" / "healthy.yaml").read_text(encoding="utf-8")


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str, *fragments: str, exit_code: int = 2) -> None:
    assert code == exit_code, err
    assert err.startswith("planetias: error: "), err
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, f"{fragment!r} not in {err!r}"


def edited(tmp_path, old: str, new: str, name: str = "bad.yaml") -> str:
    assert old in HEALTHY, old
    path = tmp_path / name
    path.write_text(HEALTHY.replace(old, new, 1), encoding="utf-8")
    return str(path)


# (replace this, with this, expected fragments of the message)
FILE_CASES = {
    "unknown key with suggestion": (
        "  module_mm: 1.5",
        "  modul_mm: 1.5",
        ["gearset.modul_mm = 1.5: unknown key, did you mean gearset.module_mm?"],
    ),
    "unknown section with suggestion": (
        "damping:",
        "dampng:",
        ["dampng = {", "unknown key, did you mean damping?"],
    ),
    "wrong type": (
        "  module_mm: 1.5",
        "  module_mm: big",
        ["gearset.module_mm = 'big': must be a number in [0.05, 100]"],
    ),
    "out of range": (
        "  pressure_angle_deg: 20.0",
        "  pressure_angle_deg: 50.0",
        ["gearset.pressure_angle_deg = 50.0: must be a number in (0, 45)"],
    ),
    "damping out of range": (
        "  mesh_ratio: 0.05 ",
        "  mesh_ratio: 3.0 ",
        ["damping.mesh_ratio = 3.0: must be a number in [0, 2)"],
    ),
    "non-integer teeth": (
        "    sun: 21\n",
        "    sun: 21.5\n",
        ["gearset.teeth.sun = 21.5: must be an integer in [1, 1000]"],
    ),
    "negative teeth": (
        "    sun: 21\n",
        "    sun: -3\n",
        ["gearset.teeth.sun = -3: must be an integer in [1, 1000]"],
    ),
    "boolean is not a number": (
        "  load_torque_Nm: 75.0",
        "  load_torque_Nm: true",
        ["operating.load_torque_Nm = true: must be a number in [0, 1e+07]"],
    ),
    "choice with suggestion": (
        "  integrator: cvodes",
        "  integrator: cvode",
        ["simulation.integrator = 'cvode': must be one of 'cvodes', 'idas'", "'cvodes'?"],
    ),
    "section given as a value": (
        "  masses_kg:\n    sun: 2.12\n    planet: 0.32\n    ring: 0.58\n    carrier: 4.79\n",
        "  masses_kg: 7.81\n",
        ["gearset.masses_kg = 7.81: must be a section (a mapping of sun, planet, ring, carrier)"],
    ),
    "schema version": ("schema_version: 1", "schema_version: 2", ["schema_version = 2"]),
    "planets not equally spaced": (
        "  planets: 3",
        "  planets: 4",
        ["gearset.teeth: (sun_teeth + ring_teeth)/planets = (21 + 84)/4", "equally spaced"],
    ),
    "colliding planets": ("  planets: 3", "  planets: 5", ["gearset.planets:", "collide"]),
    "inconsistent profile shifts": (
        "    sun: null ",
        "    sun: 0.3 ",
        ["gearset.profile_shift:", "sun-planet centre distance from its profile shifts"],
    ),
    "inconsistent ring shift": (
        "    ring: null\n",
        "    ring: 0.0\n",
        ["gearset.profile_shift:", "ring-planet centre distance"],
    ),
    "both shaft forms": (
        "    diameter_mm: 20.0\n",
        "    diameter_mm: 20.0\n    torsional_stiffness_Nm_per_rad: 1000.0\n",
        ["shafts.sun = {", "give shafts.sun.diameter_mm and shafts.sun.length_mm or"],
    ),
    "half a shaft": (
        "    length_mm: 150.0\n  # ASSUMPTION: the ring",
        "  # ASSUMPTION: the ring",
        ["missing required key: shafts.sun.length_mm"],
    ),
    "negative stiffness": (
        "torsional_stiffness_Nm_per_rad: 1.0e7",
        "torsional_stiffness_Nm_per_rad: -1.0e7",
        [
            "shafts.ring.torsional_stiffness_Nm_per_rad = -10000000.0: must be",
            "a number >= 0 and <= 1e+13 or 'rigid'",
        ],
    ),
}


@pytest.mark.parametrize("case", list(FILE_CASES), ids=list(FILE_CASES))
def test_bad_file_gives_one_line_error(case, tmp_path, capsys):
    old, new, fragments = FILE_CASES[case]
    path = edited(tmp_path, old, new)
    code, out, err = run(capsys, "orders", path)
    assert out == ""
    assert_one_line_error(code, err, f"planetias: error: {path}: ", *fragments)


def test_missing_keys_are_listed_in_one_line(tmp_path, capsys):
    text = re.sub(r"\noperating:\n(  .*\n)+", "\n", HEALTHY)
    text = text.replace("  ppr: 2500 ", "  # ppr removed ")
    path = tmp_path / "missing.yaml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run(capsys, "scenario", str(path))
    assert_one_line_error(
        code,
        err,
        "missing required keys: operating.input_speed_rpm, operating.load_torque_Nm, encoder.ppr",
    )


def test_undercut_sun_names_the_key(capsys):
    code, _, err = run(
        capsys,
        "orders",
        "paper/healthy",
        "--set",
        "gearset.teeth.sun=12",
        "--set",
        "gearset.teeth.planet=36",
    )
    assert_one_line_error(code, err, "gearset.teeth.sun:", "undercut")


def test_fault_tooth_beyond_the_sun(capsys):
    code, _, err = run(capsys, "orders", "paper/sun_fault", "--set", "condition.sun_fault.tooth=21")
    assert_one_line_error(code, err, "condition.sun_fault.tooth:", "below sun_teeth=21")


def test_fault_section_needs_its_stiffness_loss(capsys):
    code, _, err = run(capsys, "orders", "paper/healthy", "--set", "condition.sun_fault.tooth=3")
    assert_one_line_error(
        code,
        err,
        "missing required key: condition.sun_fault.stiffness_loss "
        "(needed for condition.sun_fault.kind = 'uniform')",
    )


@pytest.mark.parametrize(
    ("override", "fragments"),
    [
        ("gearset.teeth.sun", ["--set 'gearset.teeth.sun': expected dotted.key=value"]),
        ("=3", ["is not a dotted key"]),
        ("gearset..sun=3", ["is not a dotted key"]),
        (
            "gearset.teeth.sunn=24",
            ["gearset.teeth.sunn: unknown key, did you mean gearset.teeth.sun?"],
        ),
        ("gearset.tooth.sun=24", ["gearset.tooth: unknown key, did you mean gearset.teeth?"]),
        ("gearset.module_mm.x=1", ["gearset.module_mm is a value, not a section"]),
        ("gearset.teeth=21", ["gearset.teeth is a section"]),
        ("gearset.teeth.sun=[1, 2", ["YAML syntax error"]),
        (
            "gearset.teeth.sun=-3",
            ["gearset.teeth.sun = -3 (from --set): must be an integer in [1, 1000]"],
        ),
    ],
)
def test_bad_set_gives_one_line_error(override, fragments, capsys):
    code, _, err = run(capsys, "orders", "paper/healthy", "--set", override)
    assert_one_line_error(code, err, *fragments)


def test_yaml_syntax_error_gives_the_line(tmp_path, capsys):
    path = edited(tmp_path, "  module_mm: 1.5\n", "  module_mm: [1.5\n")
    line = HEALTHY.splitlines().index("  module_mm: 1.5") + 1
    code, _, err = run(capsys, "orders", path)
    assert_one_line_error(code, err, "YAML syntax error")
    assert re.search(rf"{re.escape(path)}:{line + 1}:\d+: ", err), err


def test_duplicate_key_is_an_error(tmp_path, capsys):
    path = edited(tmp_path, "  planets: 3\n", "  planets: 3\n  planets: 4\n")
    line = HEALTHY.splitlines().index("  planets: 3") + 2
    code, _, err = run(capsys, "orders", path)
    assert_one_line_error(code, err, f":{line}:", "duplicate key 'planets'")


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        (
            "- a\n- b\n",
            "must be a mapping of sections (schema_version, gearset, ...), but it is a list",
        ),
        ("", "but it is empty"),
        ("just text\n", "but it is a str"),
        ("a: 1\n---\nb: 2\n", "several YAML documents"),
    ],
)
def test_non_mapping_document(text, fragment, tmp_path, capsys):
    path = tmp_path / "odd.yaml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run(capsys, "orders", str(path))
    assert_one_line_error(code, err, fragment)


def test_unsafe_yaml_tag_is_rejected(tmp_path, capsys):
    marker = tmp_path / "pwned"
    path = tmp_path / "unsafe.yaml"
    path.write_text(
        f"schema_version: 1\nname: !!python/object/apply:os.system ['touch {marker}']\n",
        encoding="utf-8",
    )
    code, _, err = run(capsys, "orders", str(path))
    assert_one_line_error(code, err, f"{path}:2:", "unsupported YAML tag", "python/object/apply")
    assert not marker.exists()


def test_not_utf8(tmp_path, capsys):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(HEALTHY.replace("Table 1", "T\xe4ble 1").encode("latin-1"))
    code, _, err = run(capsys, "orders", str(path))
    assert_one_line_error(code, err, "is not UTF-8 text")


def test_missing_file_and_unknown_shipped_name(tmp_path, capsys):
    code, _, err = run(capsys, "orders", str(tmp_path / "nope.yaml"))
    assert_one_line_error(code, err, "nope.yaml: no such file or shipped scenario")
    code, _, err = run(capsys, "orders", "paper/helthy")
    assert_one_line_error(code, err, "did you mean paper/healthy?")
    code, _, err = run(capsys, "orders", str(tmp_path))
    assert_one_line_error(code, err, "is a directory")


def test_bad_command_line(capsys):
    code, _, err = run(capsys, "ordrs", "paper/healthy")
    assert_one_line_error(code, err, "invalid choice: 'ordrs'", "did you mean 'orders'?")
    code, _, err = run(capsys, "orders")
    assert_one_line_error(code, err, "the following arguments are required: SCENARIO")
    code, _, err = run(capsys, "orders", "paper/healthy", "--bogus")
    assert_one_line_error(code, err, "unrecognized arguments: --bogus")


def test_errors_are_scenario_errors_in_the_api(tmp_path):
    with pytest.raises(ScenarioError, match=r"^<dict>: the document must be a mapping"):
        scenario_from_dict([1, 2])
    path = edited(tmp_path, "    sun: 21\n", "    sun: -3\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == f"{path}: gearset.teeth.sun = -3: must be an integer in [1, 1000]"
    document = load_yaml_file(SCENARIO_DIR / "paper" / "healthy.yaml")
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(document, overrides=["gearset.planets=4"])
    assert info.value.key == "gearset.teeth"
    assert "\n" not in str(info.value)
