"""The shipped scenario files, and finding a scenario given by path or by name."""

from __future__ import annotations

import difflib
import os
from pathlib import Path

from .errors import ScenarioError
from .recordings.input_files import shown_path

__all__ = ["SCENARIO_DIR", "resolve_scenario", "shipped_scenarios"]

#: The folder of the shipped scenarios (``paper/``, ``validation/``, ``realistic/``, ...).
SCENARIO_DIR = Path(__file__).resolve().parent


def shipped_scenarios() -> dict[str, Path]:
    """The shipped scenario files by name, e.g. ``{"paper/healthy": Path(...), ...}``."""
    return {
        f"{path.parent.name}/{path.stem}": path
        for path in sorted(SCENARIO_DIR.glob("*/*.yaml"))
        if not path.parent.name.startswith((".", "_"))
    }


def _display_shipped(path: Path, name: str) -> str:
    """A shipped file's path relative to the working directory if under it, else its name."""
    try:
        resolved, cwd = path.resolve(), Path.cwd().resolve()
        if resolved.is_relative_to(cwd):
            return str(resolved.relative_to(cwd))
    except OSError:
        pass
    return f"{name}.yaml"


def resolve_scenario(spec: str | os.PathLike[str]) -> tuple[Path, str]:
    """Find a scenario given as a path or a shipped name such as ``"paper/sun_fault"``.

    Returns
    -------
    (Path, str)
        The file and the name to show in messages.

    Raises
    ------
    ScenarioError
        If neither a file nor a shipped scenario has that name (with the closest names).
    """
    if not isinstance(spec, str | os.PathLike) or not str(spec).strip():
        raise ScenarioError(
            "give a scenario file or a shipped name such as paper/healthy", source=repr(spec)
        )
    path = Path(spec)
    if path.is_file():
        return path, shown_path(spec)
    shipped = shipped_scenarios()
    name = str(spec).removesuffix(".yaml").removeprefix("scenarios/")
    if name in shipped:
        return shipped[name], _display_shipped(shipped[name], name)
    if path.exists():
        from .recordings.input_files import check_input_file

        try:
            check_input_file(path, "scenario")
        except ValueError as error:
            raise ScenarioError(str(error).partition(": ")[2], source=shown_path(spec)) from None
        raise ScenarioError("is not a file", source=shown_path(spec))
    close = difflib.get_close_matches(name, list(shipped), n=2, cutoff=0.75)
    hint = f"did you mean {' or '.join(close)}?" if close else f"shipped: {', '.join(shipped)}"
    raise ScenarioError(f"no such file or shipped scenario; {hint}", source=shown_path(spec))
