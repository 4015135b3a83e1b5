"""The table of a batch: one row per recording, as ``results.csv`` and ``results.parquet``.

A row is flattened from the recording's result document (``results/<name>.json``, written by
:mod:`.engine`): where it came from, its hashes, the verdict, each estimate with its
standard deviation and 95 % interval, the adequacy of the selected model, the time taken, and
the one-line error of a recording that failed. Both files are rewritten atomically whenever a
recording ends, so at any moment they hold every recording done so far; the CSV needs nothing
beyond the standard library to read (``planetias trend`` reads it), the Parquet file keeps the
types (pyarrow).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

__all__ = [
    "COLUMNS",
    "ESTIMATES",
    "check_parquet",
    "read_table",
    "row_from_document",
    "write_tables",
]

#: The identification's estimates in the table, each as ``NAME``, ``NAME_std``, ``NAME_lo``
#: and ``NAME_hi`` (the 95 % interval).
ESTIMATES = (
    "tooth_stiffness_loss",
    "eccentricity_depth",
    "eccentricity_offset_um",
    "eccentricity_phase_deg",
    "load_torque",
    "input_speed",
    "mesh_stiffness_factor",
)

_HEAD = {
    "name": "string",
    "file": "string",
    "gearbox": "string",
    "time": "string",
    "scenario": "string",
    "overrides": "string",
    "content_hash": "string",
    "task_hash": "string",
    "status": "string",
    "verdict": "string",
    "diagnosis_verdict": "string",
    "kurtosis_reconstructed": "float64",
}
_TAIL = {
    "fault_tooth": "int64",
    "residual_over_noise": "float64",
    "adequate": "bool",
    "seconds": "float64",
    "error": "string",
}

#: Every column and its type (Arrow type names).
COLUMNS = {
    **_HEAD,
    **{f"{name}{suffix}": "float64" for name in ESTIMATES for suffix in ("", "_std", "_lo", "_hi")},
    **_TAIL,
}


def _number(value):
    if value is None or isinstance(value, str) or isinstance(value, bool):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def row_from_document(doc: dict) -> dict:
    """One table row from a recording's result document (missing values are None)."""
    diagnosis = doc.get("diagnosis") or {}
    identification = doc.get("identification") or {}
    adequacy = identification.get("adequacy") or {}
    row = {
        "name": doc.get("name"),
        "file": doc.get("recording"),
        "gearbox": doc.get("gearbox"),
        "time": doc.get("time") or None,
        "scenario": doc.get("scenario"),
        "overrides": ";".join(doc.get("overrides") or ()) or None,
        "content_hash": doc.get("content_hash"),
        "task_hash": doc.get("task_hash"),
        "status": doc.get("status"),
        "verdict": identification.get("verdict") or diagnosis.get("verdict"),
        "diagnosis_verdict": diagnosis.get("verdict"),
        "kurtosis_reconstructed": _number(diagnosis.get("kurtosis_reconstructed")),
    }
    for name in ESTIMATES:
        entry = identification.get(name) or {}
        interval = entry.get("ci95") or (None, None)
        row[name] = _number(entry.get("value"))
        row[f"{name}_std"] = _number(entry.get("std"))
        row[f"{name}_lo"] = _number(interval[0])
        row[f"{name}_hi"] = _number(interval[1])
    tooth = identification.get("fault_tooth")
    row["fault_tooth"] = None if tooth is None else int(tooth)
    row["residual_over_noise"] = _number(adequacy.get("residual_over_noise"))
    row["adequate"] = adequacy.get("adequate")
    row["seconds"] = _number(doc.get("seconds"))
    row["error"] = doc.get("error")
    return row


def _csv_text(rows: list[dict], columns: dict) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: "" if row.get(k) is None else row[k] for k in columns})
    return buffer.getvalue()


def _parquet_bytes(rows: list[dict], columns: dict) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = pa.schema([(name, pa.type_for_alias(kind)) for name, kind in columns.items()])
    table = pa.Table.from_pylist([{k: row.get(k) for k in columns} for row in rows], schema)
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()


def write_tables(
    rows: list[dict], folder: str | Path, parquet: bool = True, columns: dict | None = None
) -> list[Path]:
    """Write ``results.csv`` (and ``results.parquet``) into ``folder`` atomically.

    ``columns`` maps each column to its Arrow type name (default :data:`COLUMNS`).
    """
    from ...infrastructure.atomic import atomic_write_files

    folder = Path(folder)
    columns = COLUMNS if columns is None else columns
    files = {folder / "results.csv": _csv_text(rows, columns).encode("utf-8")}
    if parquet:  # the two as a set: never a new CSV beside an old Parquet table
        files[folder / "results.parquet"] = _parquet_bytes(rows, columns)
    return atomic_write_files(files)


#: Largest ``results.csv`` read [bytes], and longest cell [characters] (an error message is
#: one line of at most a few hundred).
MAX_TABLE_BYTES = 1 << 30
_LONGEST_CELL = 10_000


def _typed(cell: str, kind: str, where: str):
    """A cell of a column of Arrow type ``kind``; ValueError naming ``where`` otherwise."""
    if len(cell) > _LONGEST_CELL:
        raise ValueError(f"{where}: a cell of {len(cell)} characters, not a batch table's")
    try:
        if kind == "float64":
            return float(cell)
        if kind == "int64":
            return int(cell)
    except ValueError:
        shown = cell if len(cell) <= 40 else cell[:40] + "..."
        raise ValueError(f"{where}: {shown!r} is not a number ({kind})") from None
    if kind == "bool":
        if cell not in ("True", "False"):
            raise ValueError(f"{where}: {cell[:40]!r} is not True or False")
        return cell == "True"
    return cell


def read_table(path: str | Path) -> list[dict]:
    """Rows of a ``results.csv``, typed by :data:`COLUMNS` (empty cells are None).

    Raises
    ------
    ValueError
        A file that is not a batch table, one line naming it (and the row and column): not
        UTF-8, a missing column, a cell that is not of its column's type, a time that is
        neither ISO 8601 nor a number, a cell longer than any the batch writes.
    """
    from ..recordings.input_files import read_input_text, shown_path
    from .manifest import _check_time

    shown = shown_path(path)
    text = read_input_text(path, "batch table", MAX_TABLE_BYTES)
    reader = csv.DictReader(io.StringIO(text))
    try:
        fields = reader.fieldnames or ()
        missing = [c for c in ("name", "gearbox", "time", "status") if c not in fields]
        if missing:
            raise ValueError(f"{shown}: not a batch table (no column {', '.join(missing)})")
        rows = []
        for number, raw in enumerate(reader, start=2):
            row = {}
            for name, kind in COLUMNS.items():
                cell = raw.get(name, "")
                where = f"{shown}: row {number}, column {name}"
                row[name] = None if cell in ("", None) else _typed(cell, kind, where)
            if row["time"]:
                try:
                    _check_time(row["time"])
                except ValueError:
                    raise ValueError(
                        f"{shown}: row {number}, column time: {row['time'][:40]!r} is neither "
                        "ISO 8601 nor a number"
                    ) from None
            rows.append(row)
    except csv.Error as error:  # a cell beyond csv's limit, a NUL byte
        raise ValueError(f"{shown}: not a batch table ({error})") from None
    return rows


def check_parquet(path: str | Path, rows: list[dict]) -> list[str]:
    """What is wrong with a ``results.parquet`` beside the CSV's ``rows``: unreadable, or
    other names or statuses than the CSV's (empty when it is fine, absent, or pyarrow is
    not installed)."""
    import importlib.util

    from ..recordings.input_files import shown_path

    path = Path(path)
    if not path.exists() or importlib.util.find_spec("pyarrow") is None:
        return []
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path, columns=["name", "status"]).to_pylist()
    except Exception as error:  # a damaged file fails in pyarrow in many ways
        text = " ".join(str(error).split())[:120]
        return [f"{shown_path(path)} cannot be read ({type(error).__name__}: {text}): rerun "
                "planetias batch on the folder to write it again"]  # fmt: skip
    if [(r["name"], r["status"]) for r in table] != [(r["name"], r["status"]) for r in rows]:
        return [f"{shown_path(path)} and results.csv disagree ({len(table)} and {len(rows)} "
                "rows): rerun planetias batch on the folder to write them again"]  # fmt: skip
    return []
