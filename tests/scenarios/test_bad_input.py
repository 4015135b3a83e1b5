"""Bad input, interrupts and crashes (issue 10): every case refused or handled, as a test.

Each case of the issue is one row: the command line, the exit code, and fragments the one
line on stderr must hold. Commands that would compute are guarded: the computation is
replaced by a function that fails the test if it is reached, so "refused before any work"
is what is tested, not how long the refusal took (the timings are in the issue's report).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from planetias import cli
from planetias.commands.support import CommandFailed
from planetias.infrastructure import atomic
from planetias.infrastructure.atomic import atomic_output_dir, atomic_write_files
from planetias.scenarios.feasibility import check_record_memory
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.recordings.recording_io import Recording, write_recording

HEALTHY = Path(load_scenario("paper/healthy").source)


def run(capsys, *argv) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_refused(code: int, err: str, exit_code: int, *fragments: str) -> None:
    assert code == exit_code, err
    assert err.startswith("planetias: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, f"{fragment!r} not in {err!r}"


@pytest.fixture
def no_computation(monkeypatch):
    """Fail the test if a simulation, comparison or identification starts."""
    from planetias.scenarios.recordings import recorder
    from planetias.scenarios.reports import simulation_report, torque_balance_comparison

    def reached(*args, **kwargs):
        raise AssertionError("the computation started before the input was refused")

    monkeypatch.setattr(simulation_report, "simulate_scenario", reached)
    monkeypatch.setattr(torque_balance_comparison, "compare_variants", reached)
    monkeypatch.setattr(torque_balance_comparison, "pin_stiffness_sweep", reached)
    monkeypatch.setattr(simulation_report, "build_model", reached)
    monkeypatch.setattr(recorder, "simulated_edges", reached)


# -- 2 and 3: what `scenario` must refuse -----------------------------------------------------
SCENARIO_CASES = {
    # a set that cannot mesh names the keys and by how much
    "sun 24: ring-planet interference": (
        "gearset.teeth.sun=24",
        ["ring-planet pair cannot mesh", "interference", "0.843 mm short",
         "gearset.teeth.sun = 24 (from --set)", "profile_shift.ring = null (derived: 1.127)"],
    ),
    "planet 32: a ring tooth the model cannot take": (
        "gearset.teeth.planet=32",
        ["the ring's flanks", "-0.04771 deg", "gearset.teeth.planet = 32 (from --set)",
         "gearset.center_distance_mm = null (derived: 39.75 mm)"],
    ),
    # absurd magnitudes, with the range in the message
    "speed 1e300 r/min": (
        "operating.input_speed_rpm=1e300",
        ["operating.input_speed_rpm = 1e+300 (from --set): must be a number in [0.1, 100000]"],
    ),
    "face width 1e300 mm": (
        "gearset.face_width_mm=1e300",
        ["gearset.face_width_mm = 1e+300 (from --set): must be a number in [0.1, 2000]"],
    ),
    "load 1e300 N m": (
        "operating.load_torque_Nm=1e300",
        ["operating.load_torque_Nm = 1e+300 (from --set): must be a number in [0, 1e+07]"],
    ),
    "mass 1e-300 kg": (
        "gearset.masses_kg.planet=1e-300",
        ["gearset.masses_kg.planet = 1e-300 (from --set): must be a number in [0.0001, 1e+06]"],
    ),
    "1e7 revolutions": (
        "simulation.carrier_revolutions=1e7",
        ["simulation.carrier_revolutions = 10000000.0 (from --set): must be a number in (0,"],
    ),
    "1e9 PPR": (
        "encoder.ppr=1e9",
        ["encoder.ppr = 1000000000.0 (from --set): must be an integer in [16, 1000000]"],
    ),
    "1e22 teeth": (
        "gearset.teeth.ring=1e22",
        ["gearset.teeth.ring = 1e+22 (from --set): must be an integer in [1, 1000]"],
    ),
    "a record that does not fit in memory": (
        "simulation.carrier_revolutions=1e5",
        ["simulation.carrier_revolutions = 100000.0 (from --set) x encoder.ppr = 2500",
         "GiB", "at this ppr at most"],
    ),
    "a rigid stiffness overflowing": (
        "shafts.ring.torsional_stiffness_Nm_per_rad=1e300",
        ["must be a number >= 0 and <= 1e+13 or 'rigid'"],
    ),
}  # fmt: skip


@pytest.mark.parametrize("case", SCENARIO_CASES)
def test_scenario_refuses(case, capsys):
    override, fragments = SCENARIO_CASES[case]
    code, out, err = run(capsys, "scenario", "paper/healthy", "--set", override)
    assert out == ""
    assert_refused(code, err, 2, *fragments)


def test_the_memory_estimate_scales_with_revolutions_and_ppr():
    document = load_scenario("paper/healthy").document
    gib = 2**30
    # (5 x 2500 x 16 + 1) samples x 14 states x 8 B x 12 arrays = 268.8 MB = 0.2503 GiB
    check_record_memory(document, available=64 * gib)
    with pytest.raises(ValueError, match=r"about 0\.2503 GiB .* 25% of this machine's 0\.5 GiB"):
        check_record_memory(document, available=int(0.5 * gib))
    check_record_memory(document, available=int(1.01 * gib))  # 0.2525 GiB allowed
    # Lin-Parker: 3 coordinates for each of the 6 bodies, positions and speeds: 36 states
    translational = load_scenario("paper/healthy", ["model.dofs=translational_torsional"])
    with pytest.raises(ValueError, match=r"about 0\.6437 GiB .* x 36 states"):
        check_record_memory(translational.document, available=int(1.01 * gib))


# -- 4: hostile YAML --------------------------------------------------------------------------
def _alias_bomb() -> str:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for level in range(1, 9):
        refs = ", ".join([f"*a{level - 1}"] * 9)
        lines.append(f"a{level}: &a{level} [{refs}]")
    return "\n".join(lines) + "\n"


YAML_CASES = {
    "1 kB alias bomb": (_alias_bomb(), ["more than 10000 nodes once its aliases are expanded"]),
    "deep flow nesting": ("a: " + "[" * 5000 + "]" * 5000 + "\n", ["nested deeper than 32"]),
    "deep block nesting": (
        "".join(" " * i + f"k{i}:\n" for i in range(60)) + " " * 60 + "v\n",
        ["nested deeper than 32"],
    ),
    "a recursive alias": ("a: &a [*a]\n", ["an alias refers to a collection that contains it"]),
    "many aliases": (
        "a: &x 1\nb: [" + ", ".join(["*x"] * 101) + "]\n",
        ["more than 100 aliases"],
    ),
    "a 40 kB file": ("description: '" + "x" * 40_000 + "'\n", ["larger than the 32768 bytes"]),
    "aliases nesting deeper than written": (
        "a0: &a0 [1]\n" + "".join(f"a{i}: &a{i} [*a{i - 1}]\n" for i in range(1, 40)),
        ["nested deeper than 32 levels once its aliases are expanded"],
    ),
}


@pytest.mark.parametrize("case", YAML_CASES)
def test_hostile_yaml_is_refused(case, tmp_path, capsys):
    text, fragments = YAML_CASES[case]
    path = tmp_path / "hostile.yaml"
    path.write_text(text, encoding="utf-8")
    code, out, err = run(capsys, "scenario", path)
    assert out == ""
    assert_refused(code, err, 2, str(path), *fragments)


def test_many_unknown_keys_are_summarised(tmp_path, capsys):
    path = tmp_path / "keys.yaml"
    path.write_text("".join(f"k{i}: 1\n" for i in range(3000)), encoding="utf-8")
    code, _, err = run(capsys, "scenario", path)
    assert_refused(code, err, 2, "k0 = 1: unknown key", "2990 more key(s) not checked")
    assert len(err) < 3000


# -- 5: options checked before the work, one exit code per kind of mistake ---------------------
def _recording(tmp_path: Path) -> Path:
    times = (1 + np.arange(2 * 2500 + 1)) * (2 * np.pi / 2500) / 18.85
    path = tmp_path / "rec.npz"
    write_recording(path, Recording(times, ppr=2500, source="test"))
    return path


OPTION_CASES = {
    "run --out ''": (["run", "paper/healthy", "--out", ""], ["--out '': give a folder name"]),
    "record --out ''": (["record", "paper/healthy", "--out", ""], ["--out '': give a file"]),
    "stiffness --out ''": (["stiffness", "paper/healthy", "--out", ""], ["--out ''"]),
    "compare --out ''": (["compare", "paper/healthy", "--out", ""], ["--out ''"]),
    "paper --out ''": (["paper", "--out", ""], ["--out ''"]),
    "ias --out ''": (["ias", "{rec}", "--out", ""], ["--out ''"]),
    "diagnose --out ''": (
        ["diagnose", "{rec}", "--scenario", "paper/healthy", "--out", ""], ["--out ''"]),
    "identify --out ''": (
        ["identify", "{rec}", "--scenario", "paper/healthy", "--out", ""], ["--out ''"]),
    "run into a file": (["run", "paper/healthy", "--out", "{file}"], ["is a file, not a folder"]),
    "record under a file": (
        ["record", "paper/healthy", "--out", "{file}/r.npz"], ["is not a folder"]),
    "run under a file": (["run", "paper/healthy", "--out", "{file}/out"], ["is a file, not a"]),
    "paper into a file": (["paper", "--out", "{file}"], ["is a file, not a folder"]),
    "compare into a file": (
        ["compare", "paper/healthy", "--out", "{file}"], ["is a file, not a folder"]),
    "ias over its input": (
        ["ias", "{rec}", "--out", "{rec}"], ["is the input", "never writes over its own input"]),
    "record over its scenario": (
        ["record", str(HEALTHY), "--out", str(HEALTHY)], ["never writes over its own input"]),
    "run --outt": (
        ["run", "paper/healthy", "--outt", "x"],
        ["unknown option '--outt' (did you mean '--out'?)"]),
    "an abbreviated option": (
        ["run", "paper/healthy", "--ou", "x"], ["unknown option '--ou'"]),
    "a misspelt flag": (
        ["run", "paper/healthy", "--out", "x", "--no-flo"],
        ["unrecognized arguments: --no-flo (did you mean '--no-floquet'?)"]),
    "compare --sweep with a bad key": (
        ["compare", "paper/healthy", "--out", "{tmp}/c", "--sweep",
         "model.planet_pin_stifness_N_per_m=1e8,1e9"],
        ["did you mean model.planet_pin_stiffness_N_per_m?"]),
    "compare --sweep out of range": (
        ["compare", "paper/healthy", "--out", "{tmp}/c", "--sweep",
         "model.planet_pin_stiffness_N_per_m=1e8,1e19"],
        ["model.planet_pin_stiffness_N_per_m = 1e+19 (from --set): must be a number in"]),
    "compare --sweep of a section": (
        ["compare", "paper/healthy", "--out", "{tmp}/c", "--sweep", "gearset=1,2"],
        ["not a numeric key"]),
    "paper --set condition.*": (
        ["paper", "--out", "{tmp}/p", "--set", "condition.sun_fault.stiffness_loss=0.3"],
        ["the four cases are the paper's four conditions"]),
    "paper --set condition=null": (
        ["paper", "--out", "{tmp}/p", "--set", "condition=null"], ["a condition cannot be set"]),
    "paper with a set that cannot mesh": (
        ["paper", "--out", "{tmp}/p", "--set", "gearset.teeth.sun=24"], ["cannot mesh"]),
    "identify --nuisance ''": (
        ["identify", "{rec}", "--scenario", "paper/healthy", "--nuisance", ""], ["--nuisance"]),
    "identify --nuisance ,": (
        ["identify", "{rec}", "--scenario", "paper/healthy", "--nuisance", ","], ["--nuisance"]),
    "identify --first-line -1": (
        ["identify", "{rec}", "--scenario", "paper/healthy", "--first-line", "-1"],
        ["--first-line -1 must be a line index >= 0"]),
    "identify --max-iterations 0": (
        ["identify", "{rec}", "--scenario", "paper/healthy", "--max-iterations", "0"],
        ["--max-iterations 0: max_iterations=0 must be an integer >= 1"]),
    "identify --fault-gears ring,moon": (
        ["identify", "{rec}", "--scenario", "paper/healthy", "--fault-gears", "ring,moon"],
        ["--fault-gears ring,moon", "'sun' and any of"]),
    "identify --fault-gears ,": (
        ["identify", "{rec}", "--scenario", "paper/healthy", "--fault-gears", ","],
        ["--fault-gears"]),
    "ias --ppr 0": (["ias", "{rec}", "--out", "{tmp}/i.npz", "--ppr", "0"], ["--ppr"]),
    "record --seed -1": (
        ["record", "paper/healthy", "--out", "{tmp}/r.npz", "--seed", "-1"], ["--seed -1"]),
}  # fmt: skip


@pytest.mark.parametrize("case", OPTION_CASES)
def test_bad_option_is_refused_before_any_work(case, tmp_path, capsys, no_computation):
    argv, fragments = OPTION_CASES[case]
    rec = _recording(tmp_path)
    file = tmp_path / "a_file"
    file.write_text("not a folder")
    before = rec.read_bytes()
    values = {"rec": str(rec), "file": str(file), "tmp": str(tmp_path)}
    code, _, err = run(capsys, *[a.format(**values) for a in argv])
    assert_refused(code, err, 2, *fragments)
    assert rec.read_bytes() == before
    assert not (tmp_path / "c").exists() and not (tmp_path / "p").exists()


def test_the_same_out_mistake_has_the_same_code_in_run_and_record(tmp_path, capsys):
    file = tmp_path / "a_file"
    file.write_text("x")
    codes = {
        command: run(capsys, command, "paper/healthy", "--out", f"{file}/{name}")[0]
        for command, name in (("run", "out"), ("record", "r.npz"), ("stiffness", "s"))
    }
    assert codes == {"run": 2, "record": 2, "stiffness": 2}


# -- 1: interrupts ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "error",
    [RuntimeError("CVODES failed: loosen the tolerances"), CommandFailed("solver failed"),
     ValueError("not a number")],
)  # fmt: skip
def test_an_error_after_ctrl_c_is_an_interrupt(error, monkeypatch, capsys, tmp_path):
    """CasADi turns a SIGINT inside SUNDIALS into a RuntimeError ('solver failed'), which the
    simulation may wrap again: whatever follows a Ctrl-C is reported as the interrupt."""
    from planetias.commands import simulate as commands_simulate

    def solver(scenario, quiet, floquet=True):
        with atomic_output_dir(tmp_path / "out") as out:
            out.write_text("half.txt", "half")
            try:
                os.kill(os.getpid(), signal.SIGINT)  # delivered to main's handler
                time.sleep(1)
            except KeyboardInterrupt:
                raise error from None

    monkeypatch.setattr(commands_simulate, "_simulate", solver)
    code, _, err = run(capsys, "run", "paper/healthy", "--out", tmp_path / "run")
    assert code == 130 and err == "planetias: interrupted\n"
    assert not (tmp_path / "out").exists() and not (tmp_path / "run").exists()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored


def test_sigterm_exits_143_and_cleans_up(tmp_path):
    script = (
        "import os, signal, sys, time\n"
        "from planetias import cli\n"
        "from planetias.commands import simulate as commands_simulate\n"
        "def simulate(scenario, quiet, floquet=True):\n"
        "    os.kill(os.getpid(), signal.SIGTERM)\n"
        "    time.sleep(5)\n"
        "commands_simulate._simulate = simulate\n"
        "sys.exit(cli.main(['run', 'paper/healthy', '--out', sys.argv[1]]))\n"
    )
    out = tmp_path / "run"
    done = subprocess.run(
        [sys.executable, "-c", script, str(out)], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 143 and done.stderr == "planetias: interrupted\n", done.stderr
    assert not out.exists()


@pytest.mark.slow
def test_ctrl_c_during_an_integration_exits_130(tmp_path):
    out = tmp_path / "run"
    # a transient over 40 revolutions integrates the whole record: about 19 s on an idle
    # machine (a periodic run integrates one period and was over before the signal came)
    command = [sys.executable, "-m", "planetias.cli", "run", "paper/sun_fault", "-q"]
    command += ["--set", "simulation.steady_state=transient"]
    command += ["--set", "simulation.carrier_revolutions=40"]
    process = subprocess.Popen([*command, "--out", str(out)], stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)  # model built, integrating
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert err.rstrip().endswith("planetias: interrupted")
    assert "solver" not in err.lower().replace("rhs failed", "")
    assert not out.exists() or not any(out.iterdir())


def _dead_pid() -> int:
    pid = 4_000_000
    while True:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return pid
        except PermissionError:
            pass
        pid += 1


def test_temporaries_of_a_killed_run_are_removed_by_the_next(tmp_path):
    dead, alive = _dead_pid(), os.getppid()
    stale_dir = tmp_path / f".planetias-tmp-{dead}-abc"
    stale_dir.mkdir()
    (stale_dir / "fig.png").write_bytes(b"half")
    stale_file = tmp_path / f".planetias-tmp-{dead}-r.npz.xyz"
    stale_file.write_bytes(b"half")
    running = tmp_path / f".planetias-tmp-{alive}-def"
    running.mkdir()
    with atomic_output_dir(tmp_path) as out:
        out.write_text("summary.json", "{}")
    assert not stale_dir.exists() and not stale_file.exists()
    assert running.exists()  # another run, still going
    stale_dir.mkdir()
    atomic_write_files({tmp_path / "r.npz": b"data"})
    assert not stale_dir.exists()


def test_a_killed_run_leaves_its_staging_to_the_next(tmp_path):
    script = (
        "import os, signal, sys\n"
        "from planetias.infrastructure.atomic import atomic_output_dir\n"
        "with atomic_output_dir(sys.argv[1]) as out:\n"
        "    out.write_text('a.txt', 'half')\n"
        "    os.kill(os.getpid(), signal.SIGKILL)\n"
    )
    subprocess.run([sys.executable, "-c", script, str(tmp_path)], timeout=60, check=False)
    assert [p.name[:15] for p in tmp_path.iterdir()] == [".planetias-tmp-"]
    with atomic_output_dir(tmp_path) as out:
        out.write_text("b.txt", "whole")
    assert sorted(p.name for p in tmp_path.iterdir()) == [".planetias-manifest.json", "b.txt"]


# -- 6: outputs as a unit ---------------------------------------------------------------------
def test_a_new_run_replaces_the_previous_set_as_a_whole(tmp_path):
    (tmp_path / "notes.txt").write_text("the user's")
    with atomic_output_dir(tmp_path) as out:
        out.write_json("identification.json", {"identified": True})
        out.write_bytes("fit.png", b"png")
        out.write_bytes("figures/residual.png", b"png")
    with atomic_output_dir(tmp_path) as out:  # a refused recording: JSON and quality only
        out.write_json("identification.json", {"identified": False})
        out.write_bytes("quality.png", b"png")
    names = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert names == [
        ".planetias-manifest.json",
        "identification.json",
        "notes.txt",
        "quality.png",
    ]
    manifest = json.loads((tmp_path / ".planetias-manifest.json").read_text())
    assert manifest == {"files": ["identification.json", "quality.png"]}


def test_a_failed_run_keeps_the_previous_set(tmp_path):
    with atomic_output_dir(tmp_path) as out:
        out.write_bytes("fit.png", b"old")
    with pytest.raises(RuntimeError), atomic_output_dir(tmp_path) as out:
        out.write_bytes("identification.json", b"new")
        raise RuntimeError("fit failed")
    assert (tmp_path / "fit.png").read_bytes() == b"old"
    assert not (tmp_path / "identification.json").exists()


def test_a_manifest_never_removes_files_outside_the_folder(tmp_path):
    outside = tmp_path / "precious.txt"
    outside.write_text("keep")
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / ".planetias-manifest.json").write_text(
        json.dumps({"files": ["../precious.txt", str(outside), 3]})
    )
    with atomic_output_dir(folder) as out:
        out.write_text("a.txt", "a")
    assert outside.read_text() == "keep"


def test_a_failed_run_into_a_new_folder_leaves_no_folder(tmp_path):
    with pytest.raises(ValueError), atomic_output_dir(tmp_path / "new" / "out") as out:
        out.write_text("a.txt", "a")
        raise ValueError("bad")
    assert list(tmp_path.iterdir()) == []


def test_files_written_as_a_unit_replace_nothing_until_all_are_written(tmp_path, monkeypatch):
    first, second = tmp_path / "r.npz", tmp_path / "r.npz.truth.json"
    first.write_bytes(b"old data")
    second.write_bytes(b"old truth")
    moved = []
    real_replace = atomic.os.replace
    monkeypatch.setattr(atomic.os, "replace", lambda a, b: (moved.append(b), real_replace(a, b)))
    atomic_write_files({first: b"new data", second: b"new truth"})
    assert moved == [first, second]  # the recording before the truth that describes it
    assert first.read_bytes() == b"new data" and second.read_bytes() == b"new truth"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.npz", "r.npz.truth.json"]


@pytest.mark.parametrize("last", [1e300, 1e6])
@pytest.mark.parametrize("command", ["ias", "diagnose"])
def test_a_recording_with_an_absurd_time_is_refused(command, last, tmp_path, capsys):
    """The pulse-train check would allocate an array of the record's span (numpy's 'Maximum
    allowed size exceeded' at 1e300 s; 3.5 s and 330 MB at 1e6 s): refused first."""
    rec = tmp_path / "rec.npz"
    times = np.append((1 + np.arange(5000)) * (2 * np.pi / 2500) / 18.85, last)
    np.savez(rec, pulse_times_s=times, ppr=np.int64(2500))  # a hostile file, not ours
    extra = ["--out", tmp_path / "i.npz"] if command == "ias" else ["--scenario", "paper/healthy"]
    code, _, err = run(capsys, command, rec, *extra)
    if last > 1e10:  # the reader refuses a time no recording has
        assert_refused(code, err, 2, "pulse_times_s[5000]", "not a timestamp of a recording")
    else:  # a plausible time, an implausible span: the command refuses it before allocating
        assert_refused(code, err, 2, "median pulse intervals for 5001 pulses", "a time is wrong")


def test_the_memory_estimate_counts_the_samples_record_simulates():
    from planetias.model import encoder_edges
    from planetias.scenarios import feasibility

    assert feasibility.RECORD_OVERSAMPLE == encoder_edges.RECORD_OVERSAMPLE
