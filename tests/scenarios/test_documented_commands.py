"""Every ``planetias`` command shown in README.md and docs/*.md is valid as written.

Each command is parsed by the real parser and its scenario loaded with its ``--set``
overrides (the schema, the mesh check and the memory estimate), and ``compare``'s ``--sweep``
is checked at every value: everything a command checks before it starts work. The quick
commands (``list``, ``keys``, ``scenario``, ``orders``) are run to the end; the long ones
(``run``, ``paper``, ``compare``, ``modes``) run in their own tests and in CI.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from planetias import cli
from planetias.commands.compare import _check_sweep, _parse_sweep
from planetias.scenarios.loader import load_scenario

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
QUICK = {"list", "keys", "scenario", "check", "orders"}
_PLACEHOLDER = re.compile(r"\b[A-Z][A-Z_]*\b|\[|\]|\.\.\.")


def documented_commands() -> list[tuple[str, str]]:
    """``(document, command)`` for each concrete ``planetias ...`` command in the docs."""
    found = []
    for document in DOCUMENTS:
        text = document.read_text(encoding="utf-8")
        candidates = []
        for block in re.findall(r"```(?:bash|sh|console)?\n(.*?)```", text, re.S):
            for line in block.splitlines():
                candidates += [part.strip() for part in line.split("&&")]
        for span in re.findall(r"`(planetias [^`]+)`", text):
            words = span.split()[1:]
            # a command, not the mention of one in prose ('planetias run --no-floquet', '...
            # `planetias record paper/sun_fault` with the two --sets above'): an option and
            # a value or argument
            options = [w for w in words[1:] if w.startswith("-")]
            others = [w for w in words[1:] if not w.startswith("-")]
            if words[0] in ("list", "keys") or (options and others):
                candidates.append(span)
        for command in candidates:
            if not command.startswith("planetias ") or _PLACEHOLDER.search(command):
                continue
            found.append((document.name, command))
    return sorted(set(found))


COMMANDS = documented_commands()


def test_the_docs_show_commands():
    names = {shlex.split(c)[1] for _, c in COMMANDS}
    assert {"paper", "run", "compare", "modes"} <= names, names


@pytest.mark.parametrize(("document", "command"), COMMANDS, ids=[c for _, c in COMMANDS])
def test_documented_command_is_valid_as_written(document, command, capsys, tmp_path):
    argv = shlex.split(command)[1:]
    parser, broken = cli.build_parser()
    assert not broken
    args = parser.parse_args(argv)  # a UsageError fails the test with argparse's message
    scenario = None
    if getattr(args, "scenario", None):
        scenario = load_scenario(args.scenario, overrides=getattr(args, "overrides", ()))
    if args.command_name == "paper":
        for name in ("healthy", "sun_fault", "sun_eccentricity", "sun_fault_eccentricity"):
            load_scenario(f"paper/{name}", overrides=args.overrides)
    if getattr(args, "sweep", None):
        _check_sweep(scenario, *_parse_sweep(args.sweep))
    if args.command_name in QUICK:
        assert cli.main(argv) == 0, capsys.readouterr().err
