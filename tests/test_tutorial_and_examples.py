"""Every command of the torque-balance tutorial and every example runs (no window opens)."""

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from planetias.cli import main

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "docs" / "tutorial-torque-balance.md"
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
# Commands the tutorial says exit with an error code.
EXPECTED_EXIT = {"planetias modes paper/healthy --set model.planet_pin_stiffness_N_per_m=2e8": 1}


def tutorial_commands() -> list[str]:
    blocks = re.findall(r"```bash\n(.*?)```", TUTORIAL.read_text(), re.S)
    return [line.strip() for block in blocks for line in block.splitlines() if line.strip()]


def test_tutorial_has_commands():
    assert len(tutorial_commands()) >= 4


@pytest.mark.slow
@pytest.mark.parametrize("command", tutorial_commands())
def test_tutorial_command_runs(command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = shlex.split(command)
    assert argv[0] == "planetias"
    code = main(argv[1:])
    assert code == EXPECTED_EXIT.get(command, 0), capsys.readouterr().err
    if "--out" in argv:
        out = tmp_path / argv[argv.index("--out") + 1]
        assert any(out.iterdir())


@pytest.mark.slow
@pytest.mark.parametrize("script", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    result = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "out")],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip()
