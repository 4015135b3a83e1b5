"""What a batch is made of: the recordings, each with its scenario, overrides, gearbox and time.

A batch is given either as recordings on the command line (all with one scenario and the same
``--set`` overrides) or as a manifest, a CSV file with a header row::

    recording,scenario,set,gearbox,time
    wt01/2026-11-02.csv,paper/healthy,,WT01,2026-11-02T10:00:00
    wt01/2026-12-01.csv,paper/healthy,operating.load_torque=60,WT01,2026-12-01T10:00:00
    wt02/2026-12-01.csv,bench.yaml,encoder.ppr=2048;operating.load_torque=50,WT02,2026-12-01

Columns (only ``recording`` is required; names are case-sensitive):

``recording``
    The recording's path; a relative path is taken from the manifest's folder.
``scenario``
    The row's scenario file or shipped name (default: ``--scenario``); a relative file path
    is taken from the manifest's folder when it exists there.
``set``
    ``KEY=VALUE`` overrides separated by ``;``, applied after the command's own ``--set``.
``gearbox``
    Which gearbox the recording is of (``planetias trend`` groups by it; default: the
    recording's folder name).
``time``
    When it was recorded: ISO 8601 (``2026-12-01`` or ``2026-12-01T10:00:00``) or a number
    (seconds, hours, any unit of the user's; trends only compare them). Default: empty.

Every error is one line naming the file, the row (the header is row 1) and the column.
"""

from __future__ import annotations

import csv
import datetime
from dataclasses import dataclass
from pathlib import Path

from ..errors import one_line
from ..recordings.input_files import shown, shown_path

__all__ = [
    "COLUMNS",
    "BatchItem",
    "ManifestError",
    "check_items",
    "items_from_recordings",
    "read_manifest",
    "time_value",
]

#: Largest manifest read [bytes] (a million rows of a hundred characters).
MAX_MANIFEST_BYTES = 100 * 2**20

#: The manifest's columns, in the order they are documented.
COLUMNS = ("recording", "scenario", "set", "gearbox", "time")


class ManifestError(ValueError):
    """A manifest that cannot be read, one line: file, row, column, what is wrong (a newline
    of a cell escaped)."""

    def __init__(self, message: str):
        super().__init__(one_line(message))


@dataclass(frozen=True)
class BatchItem:
    """One recording of a batch.

    Attributes
    ----------
    recording : str
        Path of the recording (absolute).
    scenario : str
        Scenario file (absolute) or shipped name.
    overrides : tuple of str
        ``KEY=VALUE`` overrides, in order.
    gearbox : str
        The gearbox the recording is of.
    time : str
        When it was recorded (ISO 8601 or a number as text; empty if unknown).
    row : int or None
        Manifest row (the header is row 1), for messages.
    ppr, clock_hz, channel : optional
        ``--ppr``, ``--clock-hz`` and ``--channel`` of the command, for every recording.
    """

    recording: str
    scenario: str
    overrides: tuple[str, ...] = ()
    gearbox: str = ""
    time: str = ""
    row: int | None = None
    ppr: int | None = None
    clock_hz: float | None = None
    channel: str | None = None


def _gearbox_default(recording: Path) -> str:
    return recording.parent.name or "gearbox"


def items_from_recordings(paths, scenario: str | None, overrides=()) -> list[BatchItem]:
    """Batch items of recordings given on the command line, all with ``scenario``.

    Raises
    ------
    ManifestError
        No scenario, or a recording that does not exist.
    """
    if not scenario:
        raise ManifestError("give --scenario SCENARIO for the recordings of the command line")
    spec = _scenario_spec(scenario, Path.cwd())
    items = []
    for text in paths:
        path = Path(text)
        problem = _recording_problem(path)
        if problem:
            raise ManifestError(f"{shown_path(text)}: {problem}")
        items.append(BatchItem(str(path.resolve()), spec, tuple(overrides), _gearbox_default(path)))
    return items


def _recording_problem(path: Path) -> str | None:
    """Why ``path`` cannot be a recording (not there, not a regular file, too large), or None."""
    from ..recordings.input_files import check_input_file
    from ..recordings.recording_io import MAX_RECORDING_BYTES

    try:
        check_input_file(path, "recording", MAX_RECORDING_BYTES)
    except FileNotFoundError:
        return "no such recording"
    except ValueError as error:
        return str(error).partition(": ")[2]
    return None


def check_items(items: list[BatchItem], manifest: str | None = None) -> None:
    """Build every item's scenario (each scenario and overrides once) before any work, so
    that a ``set`` of ``encoder.ppr=-1`` or a scenario that is no scenario file is bad input
    before the batch starts, not an error row after it.

    Raises
    ------
    ManifestError
        ``MANIFEST: row N: what the loader says`` (or the recording's name without a
        manifest), one line.
    """
    from ..loader import load_scenario

    seen: set[tuple[str, tuple[str, ...]]] = set()
    for item in items:
        key = (item.scenario, item.overrides)
        if key in seen:
            continue
        seen.add(key)
        try:
            load_scenario(item.scenario, overrides=item.overrides)
        except ValueError as error:  # ScenarioError: file, key, value and range
            where = (
                f"{shown_path(manifest)}: row {item.row}"
                if manifest
                else shown_path(item.recording)
            )
            raise ManifestError(f"{where}: {error}") from None


def _scenario_spec(spec: str, folder: Path) -> str:
    candidate = folder / spec
    return str(candidate.resolve()) if candidate.is_file() else spec


def _check_time(text: str) -> str:
    try:
        float(text)
        return text
    except ValueError:
        pass
    datetime.datetime.fromisoformat(text)  # ValueError names the text
    return text


def time_value(text: str) -> float:
    """A manifest time as a number: seconds since 1970 for ISO 8601, else the number itself."""
    try:
        return float(text)
    except ValueError:
        moment = datetime.datetime.fromisoformat(text)
        if moment.tzinfo is None:
            moment = moment.replace(tzinfo=datetime.timezone.utc)
        return moment.timestamp()


def read_manifest(path: str, scenario: str | None = None, overrides=()) -> list[BatchItem]:
    """Read a manifest CSV (see the module's docstring).

    Parameters
    ----------
    path : str
        The manifest.
    scenario : str, optional
        Scenario of the rows that name none (``--scenario``).
    overrides : sequence of str
        Overrides of every row, before the row's own.

    Raises
    ------
    ManifestError
        One line: ``FILE: row N, column C: ...``.
    """
    from ..overrides import parse_override
    from ..recordings.input_files import read_input_text

    manifest = Path(path)
    folder = manifest.parent
    try:
        text = read_input_text(manifest, "manifest", MAX_MANIFEST_BYTES, encoding="utf-8-sig")
    except FileNotFoundError:
        raise ManifestError(f"{shown_path(path)}: no such manifest") from None
    except ValueError as error:
        raise ManifestError(str(error)) from None
    try:
        rows = list(csv.reader(text.splitlines()))
    except csv.Error as error:  # a field over csv's limit (128 kB), a NUL byte
        raise ManifestError(f"{shown_path(path)}: not a CSV manifest ({error})") from None
    if not rows or not any(cell.strip() for cell in rows[0]):
        raise ManifestError(
            f"{shown_path(path)}: row 1: empty manifest; the header names the columns"
        )
    header = [cell.strip() for cell in rows[0]]
    for index, name in enumerate(header):
        if name not in COLUMNS:
            raise ManifestError(
                f"{shown_path(path)}: row 1, column {index + 1}: unknown column {shown(name)} "
                "(columns: "
                f"{', '.join(COLUMNS)})"
            )
        if header.index(name) != index:
            raise ManifestError(
                f"{shown_path(path)}: row 1, column {index + 1}: {shown(name)} appears twice"
            )
    if "recording" not in header:
        raise ManifestError(
            f"{shown_path(path)}: row 1: no 'recording' column (header: {shown(','.join(header))})"
        )
    items = []
    for number, cells in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in cells):
            continue
        if len(cells) > len(header):
            raise ManifestError(
                f"{shown_path(path)}: row {number}: {len(cells)} cells for {len(header)} columns"
            )
        row = dict(zip(header, [c.strip() for c in cells] + [""] * len(header), strict=False))

        def fail(column: str, message: str, number=number) -> ManifestError:
            where = f"column {header.index(column) + 1} ({column})" if column in header else column
            return ManifestError(f"{shown_path(path)}: row {number}, {where}: {message}")

        if not row["recording"]:
            raise fail("recording", "empty: give the recording's path")
        recording = Path(row["recording"])
        if not recording.is_absolute():
            recording = folder / recording
        problem = _recording_problem(recording)
        if problem:
            name = shown(row["recording"])
            raise fail("recording", f"{problem} {name}" if "no such" in problem else problem)
        spec = row.get("scenario") or scenario
        if not spec:
            raise fail("scenario", "empty and no --scenario given")
        extra = [s.strip() for s in row.get("set", "").split(";") if s.strip()]
        for override in extra:
            try:
                parse_override(override)
            except ValueError as error:
                raise fail("set", str(error)) from None
        moment = row.get("time", "")
        if moment:
            try:
                _check_time(moment)
            except ValueError:
                raise fail(
                    "time", f"{shown(moment)} is neither ISO 8601 (2026-12-01T10:00) nor a number"
                ) from None
        items.append(
            BatchItem(
                str(recording.resolve()),
                _scenario_spec(spec, folder if row.get("scenario") else Path.cwd()),
                (*overrides, *extra),
                row.get("gearbox") or _gearbox_default(recording),
                moment,
                number,
            )
        )
    if not items:
        raise ManifestError(f"{shown_path(path)}: no rows after the header")
    return items
