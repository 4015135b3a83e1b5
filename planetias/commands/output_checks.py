"""Output paths checked before any work starts: writable, not empty, not one of the inputs."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from .support import UsageError

__all__ = ["check_output_dir", "check_output_file", "scenario_inputs"]


def scenario_inputs(args: argparse.Namespace) -> list[str]:
    """The files a command reads: its scenario (resolved if shipped) and recording."""
    from planetias.scenarios.errors import ScenarioError
    from planetias.scenarios.loader import resolve_scenario

    inputs = []
    for name in ("scenario", "recording"):
        spec = getattr(args, name, None)
        if not spec:
            continue
        try:
            inputs.append(str(resolve_scenario(spec)[0]) if name == "scenario" else spec)
        except ScenarioError:
            continue  # reported when it is loaded
    return inputs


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
    return out
