"""Output paths checked before any work starts: writable, not empty, not one of the inputs."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from .support import UsageError

__all__ = ["check_output_dir", "check_output_file", "command_inputs", "scenario_inputs"]

#: The arguments that name files a command reads.
_INPUT_OPTIONS = ("recording", "recordings", "manifest", "encoder")


def _scenario_files(spec: str, overrides=()) -> list[str]:
    """A scenario's file (resolved if shipped) and the files it names (after ``--set``)."""
    from planetias.scenarios.errors import ScenarioError
    from planetias.scenarios.loader import load_scenario, resolve_scenario

    try:
        files = [str(resolve_scenario(spec)[0])]
    except (ScenarioError, OSError, ValueError):
        return []  # reported when it is loaded
    try:
        named = load_scenario(spec, overrides=overrides).encoder.line_error_file
    except (ScenarioError, OSError, ValueError):
        named = None
    return files + ([named] if named else [])


def command_inputs(args: argparse.Namespace, scenarios=()) -> list[str]:
    """Every file a command reads: its recording(s), manifest, ``--encoder`` calibration,
    scenario (resolved if shipped) and the files that scenario names
    (``encoder.line_error_file``, after ``--set``), and those of ``scenarios`` (``(spec,
    overrides)`` pairs: a manifest's rows). Each is registered so that no output of the run
    replaces it (:func:`planetias.infrastructure.atomic.protect_input`)."""
    from planetias.infrastructure.atomic import protect_input

    inputs: list[str] = []
    for name in _INPUT_OPTIONS:
        value = getattr(args, name, None)
        if isinstance(value, str) and value:
            inputs.append(value)
        elif isinstance(value, list | tuple):
            inputs.extend(v for v in value if isinstance(v, str) and v)
    overrides = tuple(getattr(args, "overrides", ()) or ())
    spec = getattr(args, "scenario", None)
    pairs = [(spec, overrides)] if isinstance(spec, str) and spec else []
    for pair in dict.fromkeys([*pairs, *scenarios]):
        inputs.extend(_scenario_files(*pair))
    inputs = list(dict.fromkeys(inputs))
    for path in inputs:
        protect_input(path)
    return inputs


def scenario_inputs(args: argparse.Namespace) -> list[str]:
    """The files a command reads (:func:`command_inputs`)."""
    return command_inputs(args)


def _same_file(a: Path, b: str) -> bool:
    try:
        if a.exists() and Path(b).exists():
            return os.path.samefile(a, b)
        return a.resolve() == Path(b).resolve()
    except OSError:
        return False


def _writable_folder(folder: Path, shown: str, option: str) -> None:
    existing = folder
    while not existing.exists():  # the folders up to the first that exists will be created
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise UsageError(f"{option} {shown!r}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {shown!r}: the folder {existing} is not writable")


def check_output_file(
    path: str | None, inputs: Any = (), option: str = "--out", create_folder: bool = False
) -> Path:
    """Check an output file before any work: a name, in a writable folder, not an input.

    Parameters
    ----------
    path : str
        The option's value.
    inputs : iterable of str
        Files the command reads (never written over).
    option : str
        The option's name, for messages.
    create_folder : bool
        The command creates a missing folder (otherwise it must exist).

    Raises
    ------
    UsageError
        Exit code 2, one line.
    """
    from planetias.infrastructure.atomic import protect_input

    inputs = [str(source) for source in inputs if source]
    for source in inputs:
        protect_input(source)
    if path is None or not str(path).strip():
        raise UsageError(f"{option} {path!r}: give a file name")
    out = Path(path)
    if out.is_dir():
        raise UsageError(f"{option} {path!r} is a folder; give a file name")
    if not create_folder and not out.parent.is_dir():
        what = "is not a folder" if out.parent.exists() else "does not exist"
        raise UsageError(f"{option} {path!r}: the folder {out.parent} {what}")
    _writable_folder(out.parent, str(path), option)
    if out.exists() and not os.access(out, os.W_OK):
        raise UsageError(f"{option} {path!r}: the file is not writable")
    for source in inputs:
        if source and _same_file(out, str(source)):
            raise UsageError(
                f"{option} {path!r} is the input {source}: a command never writes over its "
                "own input"
            )
    return out


def check_output_dir(path: str | None, inputs: Any = (), option: str = "--out") -> Path:
    """Check an output folder before any work: a name, a folder (or creatable), writable,
    not an input file.

    Raises
    ------
    UsageError
        Exit code 2, one line.
    """
    from planetias.infrastructure.atomic import protect_input

    inputs = [str(source) for source in inputs if source]
    for source in inputs:
        protect_input(source)
    if path is None or not str(path).strip():
        raise UsageError(f"{option} {path!r}: give a folder name")
    out = Path(path)
    for source in inputs:
        if source and _same_file(out, str(source)):
            raise UsageError(
                f"{option} {path!r} is the input {source}: a command never writes over its "
                "own input"
            )
    if out.exists() and not out.is_dir():
        raise UsageError(f"{option} {path!r} is a file, not a folder")
    _writable_folder(out, str(path), option)
    for source in inputs:
        if source and _replaced_by_run(out, str(source)):
            raise UsageError(
                f"{option} {path!r}: its last run's files (.planetias-manifest.json) include "
                f"the input {source}, which this run would replace or remove: a command never "
                "writes over its own input"
            )
    return out


def _replaced_by_run(folder: Path, source: str) -> bool:
    """Whether ``source`` is one of the files the folder's last run wrote (its manifest)."""
    from planetias.infrastructure.atomic import MANIFEST
    from planetias.scenarios.recordings.input_files import parse_json, read_input_text

    try:
        listed = parse_json(read_input_text(folder / MANIFEST, "manifest", 1 << 24), "manifest")
    except (OSError, ValueError):
        return False
    names = listed.get("files") if isinstance(listed, dict) else None
    if not isinstance(names, list):
        return False
    for name in names:
        if isinstance(name, str) and name and not Path(name).is_absolute():
            if ".." not in Path(name).parts and _same_file(folder / name, source):
                return True
    return False
