"""The ``planetias`` command line: registry, exit codes, console script, lazy imports."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import types
from pathlib import Path

import pytest

from planetias import cli
from planetias.commands.support import (
    CommandFailed,
    add_command,
    jsonable,
    load_from_args,
)
from planetias.scenarios.loader import shipped_scenarios


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_command_modules_are_discovered():
    names = cli.command_modules()
    for module in ("orders", "scenario", "stiffness", "diagnose", "identify"):
        assert f"planetias.commands.{module}" in names
    assert "planetias.commands.support" not in names
    assert names == sorted(names)


def _fake_commands(monkeypatch, register) -> None:
    module = types.ModuleType("fake_planetias_commands")
    module.register = register
    monkeypatch.setitem(sys.modules, module.__name__, module)
    real = cli.command_modules()
    monkeypatch.setattr(cli, "command_modules", lambda: [*real, module.__name__])


def test_a_new_module_adds_a_command(monkeypatch, capsys):
    def hello(args):
        scenario = load_from_args(args)
        print(f"hello {scenario.gearset.sun_teeth} {args.json} {args.quiet}")
        return 0

    def fail(args):
        raise CommandFailed("the integrator gave up at t = 0.3 s")

    def boom(args):
        raise TypeError("unexpected")

    def register(subparsers):
        add_command(subparsers, "hello", hello, help="say hello")
        add_command(subparsers, "fail", fail, help="fail", scenario=False)
        add_command(subparsers, "boom", boom, help="crash", scenario=False)

    _fake_commands(monkeypatch, register)
    assert run(capsys, "hello", "paper/healthy", "--set", "gearset.teeth.sun=21", "-q") == (
        0,
        "hello 21 False True\n",
        "",
    )
    code, out, err = run(capsys, "fail")
    assert (code, out) == (1, "")
    assert err == "planetias: error: the integrator gave up at t = 0.3 s\n"
    code, _, err = run(capsys, "boom")
    assert code == 1 and err.count("\n") == 1 and "Traceback" not in err
    assert "internal error in 'boom': TypeError: unexpected" in err
    code, _, err = run(capsys, "boom", "--traceback")
    assert code == 1 and "Traceback" in err


def test_only_the_projects_own_input_errors_exit_2(monkeypatch, capsys, tmp_path):
    """A ValueError is bad input only when planetias raised it on purpose; numpy's (a bug
    in the caller) is an internal error, and --traceback shows every error's traceback."""
    import numpy as np

    def broadcast(args):
        return int((np.zeros(2) + np.zeros(3)).sum())  # ValueError from numpy

    def register(subparsers):
        add_command(subparsers, "broadcast", broadcast, help="a bug", scenario=False)

    _fake_commands(monkeypatch, register)
    code, _, err = run(capsys, "broadcast")
    assert code == 1 and "internal error in 'broadcast': ValueError: operands" in err
    assert "rerun with --traceback" in err
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    code, _, err = run(capsys, "ias", str(empty), "--out", str(tmp_path / "x.npz"))
    assert code == 2 and err == f"planetias: error: {empty}: is empty\n"
    code, _, err = run(capsys, "ias", str(empty), "--out", str(tmp_path / "x.npz"), "--traceback")
    assert code == 2 and "Traceback" in err and err.endswith(f"{empty}: is empty\n")


def test_verbose_logs_the_librarys_steps(monkeypatch, capsys):
    import logging

    from planetias.commands import orders

    real = orders.run

    def noisy(args):
        logging.getLogger("planetias.estimation.identify").info("a step")
        logging.getLogger("planetias.estimation.identify").debug("a detail")
        return real(args)

    monkeypatch.setattr(orders, "run", noisy)
    code, _, err = run(capsys, "orders", "paper/healthy")
    assert code == 0 and "a step" not in err
    code, _, err = run(capsys, "orders", "paper/healthy", "-v")
    assert code == 0 and "planetias: INFO: planetias.estimation.identify: a step" in err
    assert "a detail" not in err
    code, _, err = run(capsys, "orders", "paper/healthy", "-vv")
    assert code == 0 and "planetias: DEBUG: planetias.estimation.identify: a detail" in err


def test_a_broken_command_module_does_not_break_the_others(monkeypatch, capsys):
    def register(subparsers):
        raise ImportError("half-written module")

    _fake_commands(monkeypatch, register)
    assert run(capsys, "orders", "paper/healthy", "--json")[0] == 0
    code, _, err = run(capsys, "nosuch")
    assert code == 2 and err.count("\n") == 1
    assert "unavailable command modules: fake_planetias_commands: ImportError" in err


def test_help_and_version_exit_zero(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0 and "orders" in out and "scenario" in out
    code, out, _ = run(capsys, "orders", "--help")
    assert code == 0 and "--set KEY=VALUE" in out and "--json" in out
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.startswith("planetias ")


def test_keys_and_list(capsys):
    code, out, _ = run(capsys, "keys", "--json")
    assert code == 0
    keys = [row["key"] for row in json.loads(out)]
    assert "condition.sun_fault.stiffness_loss" in keys
    code, out, _ = run(capsys, "list", "--json")
    assert code == 0
    assert [e["name"] for e in json.loads(out)] == list(shipped_scenarios())
    code, out, _ = run(capsys, "list")
    assert code == 0 and "paper/sun_fault " in out


def test_console_script_in_a_subprocess(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("schema_version: 1\ngearset: {teeth: {sun: -3}}\n", encoding="utf-8")
    script = Path(sys.executable).with_name("planetias")  # the console script, if installed
    command = [str(script)] if script.is_file() else [sys.executable, "-m", "planetias.cli"]
    done = subprocess.run(
        [*command, "orders", str(bad)], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr == (
        f"planetias: error: {bad}: gearset.teeth.sun = -3: must be an integer in [1, 1000]\n"
    )


def test_importing_the_cli_is_cheap_and_has_no_side_effects():
    code = (
        "import sys; import planetias.cli; "
        "print([m for m in ('numpy', 'scipy', 'casadi', 'matplotlib') if m in sys.modules]); "
        "import planetias.scenarios.loader; "
        "print([m for m in ('matplotlib',) if m in sys.modules])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["[]", "[]"]
    assert done.stderr == ""


def test_json_output_is_strict():
    assert jsonable({"k": float("inf"), "n": float("nan"), "t": (1, 2)}) == {
        "k": "inf",
        "n": "nan",
        "t": [1, 2],
    }


@pytest.mark.slow
def test_stiffness_command(tmp_path, capsys):
    out_dir = tmp_path / "figures"
    argv = ("stiffness", "paper/sun_fault", "--json", "-q", "--out", str(out_dir))
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    report = json.loads(out)
    assert report["scenario"] == "paper/sun_fault"
    summary = report["summary"]
    for mesh in ("sun_planet", "ring_planet"):
        assert 0 < summary[mesh]["min"] <= summary[mesh]["mean"] <= summary[mesh]["max"]
        assert summary[mesh]["contact_ratio"] > 1
    assert (out_dir / "stiffness_summary.json").is_file()
    assert len(report["written"]) >= 2
    assert all(os.path.isfile(path) for path in report["written"])
    assert not list(out_dir.glob(".planetias-tmp-*"))
