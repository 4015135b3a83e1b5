"""CSV recordings: one timestamp a line, or columns (edge times, ticks, sampled channels).

One column
    One timestamp a line. Optional header line naming the unit, ``time_s`` (seconds) or
    ``ticks`` (counter values); comment lines ``# ppr=2500``, ``# clock_hz=1e8``,
    ``# metadata={...JSON...}`` and ``# key=value`` (kept as metadata); blank lines ignored.
    Without a header the values are seconds, or ticks when a ``clock_hz`` comment is present.
Columns
    A header of names separated by commas, semicolons or tabs, then rows of numbers. Columns
    named like ``time_s`` or ``ticks`` hold edge times or counter values; with a
    ``# sample_rate_hz=...`` comment, or a time column beside the others, the other columns
    are sampled channels of a DAQ (``A``, ``B``, ``Z``, or any name). ``--channel`` picks one
    (:mod:`planetias.scenarios.recordings.read_channels`).

A text file cut in the middle of its last line is caught when that line has no newline and is
shorter than each of the 20 lines before it (fixed-point and integer columns never shorten);
a cut that leaves a plausible value is undetectable from the file alone.
"""

from __future__ import annotations

import numpy as np

from .read_channels import settled_clock
from .recording import Recording, _assemble, _positive_clock, _positive_ppr

__all__ = ["read_text"]

_SECONDS_HEADERS = frozenset({"time_s", "t_s", "seconds", "pulse_times_s", "time [s]", "s"})
_TICKS_HEADERS = frozenset({"ticks", "counts", "count", "counter"})
_CUT_WINDOW = 20

#: Longest line read [characters]: a comment (a metadata JSON line included), a header, a row.
_LONGEST_LINE = 1 << 20


def _clip(text: str, width: int = 40) -> str:
    """``repr`` of a line's text for a message, at most ``width`` characters of it."""
    return repr(text) if len(text) <= width else f"{text[:width]!r}... ({len(text)} characters)"


def _check_lengths(lines: list[str], source: str) -> None:
    """Refuse a line longer than any recording holds, before anything is built from it."""
    if max(map(len, lines), default=0) <= _LONGEST_LINE:
        return
    number = next(k for k, line in enumerate(lines, 1) if len(line) > _LONGEST_LINE)
    line = lines[number - 1]
    raise ValueError(
        f"{source}: line {number} is {len(line)} characters long, more than the {_LONGEST_LINE} "
        f"a line of a recording may have ({_clip(line.strip())})"
    )


def _parse_comment(body: str, line_no: int, source: str, settings: dict) -> None:
    """A ``# key=value`` comment into ``settings`` (ppr, clock_hz, metadata, other keys)."""
    if "=" not in body:
        return
    key, _, value = body.partition("=")
    key, value = key.strip().lower(), value.strip()
    where = f"line {line_no}"
    if key == "ppr":
        settings["ppr"] = _positive_ppr(value, source, where)
    elif key in ("clock_hz", "clock"):
        settings["clock"] = _positive_clock(value, source, where)
    elif key == "metadata":
        from .input_files import parse_json

        meta = parse_json(value, f"{source}: {where}: metadata")
        if not isinstance(meta, dict):
            raise ValueError(f"{source}: {where}: metadata must be a JSON object")
        settings["metadata"].update(meta)
    elif key.isidentifier():
        settings["metadata"][key] = value


def _number(text: str, ticks: bool) -> float | int:
    if not ticks:
        return float(text)
    value = int(text)
    if not -(2**63) <= value < 2**63:
        raise OverflowError(f"{text} does not fit a 64-bit counter")
    return value


def read_text(
    data: bytes, source: str, channel: str | None = None, clock_hz: float | None = None
) -> Recording:
    """A CSV recording from its bytes (module docstring); ``clock_hz`` is ``--clock-hz``."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ValueError(
            f"{source}: not a recording: neither CSV text (byte {error.start} is not UTF-8) "
            "nor an NPZ, HDF5, MATLAB, TDMS or WAV file"
        ) from None
    if "\x00" in text:
        raise ValueError(f"{source}: not a recording: binary data, not CSV text")
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    del text
    ends_with_newline = lines[-1] == ""
    if ends_with_newline:
        lines.pop()
    _check_lengths(lines, source)
    settings: dict = {"ppr": None, "clock": None, "metadata": {}}
    unit = None
    start = 0
    # the preamble: blank lines, comments, and a header before the first value
    for start, line in enumerate(lines):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            _parse_comment(s[1:], start + 1, source, settings)
            continue
        try:
            float(s)
        except ValueError:
            if unit is not None:
                raise ValueError(
                    f"{source}: line {start + 1}: {_clip(s)} is not a number [{unit}]"
                ) from None
            names = _fields(s)
            if len(names) > 1 or "sample_rate_hz" in settings["metadata"]:
                return _read_columns(lines, start, names, settings, source, channel, clock_hz)
            unit = _header_unit(s, start + 1, source)
            continue
        break
    else:
        start = len(lines)
    if channel is not None and channel.strip() not in ("0", "time_s", "ticks"):
        raise ValueError(
            f"{source}: --channel {channel!r}: the file has one column (the edge times or ticks)"
        )
    settings["clock"] = settled_clock(settings["clock"], clock_hz, source)
    ticks = unit == "ticks" or (unit is None and settings["clock"] is not None)
    body = lines[start:]
    values, line_numbers, raw = _parse_values(body, start, ticks, settings, source)
    if values.size == 0:
        raise ValueError(f"{source}: holds no pulses (no value after line {start})")
    if not ends_with_newline and raw is not None and values.size > 1:
        _check_cut(raw, line_numbers, source)

    def where(k: int) -> str:
        return f"line {int(line_numbers[k])}"

    try:
        return _assemble(
            values.astype(np.int64) if ticks else values,
            ticks=ticks,
            clock=settings["clock"],
            ppr=settings["ppr"],
            metadata=settings["metadata"],
            source=source,
            where=where,
            raw=raw,
        )
    except ValueError as error:
        if not ends_with_newline and f"line {int(line_numbers[-1])}:" in str(error):
            raise ValueError(f"{error} (the file ends without a newline: truncated?)") from None
        raise


def _header_unit(text: str, line_no: int, source: str) -> str:
    name = text.strip().strip('"').strip("'").lower()
    if name in _SECONDS_HEADERS:
        return "s"
    if name in _TICKS_HEADERS:
        return "ticks"
    fields = [f for f in text.replace(";", ",").replace("\t", ",").split(",") if f.strip()]
    extra = " (one timestamp a line, one column)" if len(fields) > 1 else ""
    raise ValueError(
        f"{source}: line {line_no}: {_clip(text)} is neither a number nor a header naming the unit "
        f"('time_s' for seconds, 'ticks' for counter values){extra}"
    )


def _parse_values(body: list[str], offset: int, ticks: bool, settings: dict, source: str):
    """Values of the data lines, their 1-based line numbers, and the raw strings.

    The fast path converts every line at once; any line it cannot take (a comment, a blank,
    a bad value) sends the whole body through the line-by-line path, which names the line.
    """
    if not body:
        return np.zeros(0), np.zeros(0, dtype=np.int64), []
    convert = int if ticks else float  # one value at a time: bounded memory whatever the lines
    try:
        values = np.fromiter(map(convert, body), np.int64 if ticks else np.float64, len(body))
    except (ValueError, OverflowError):
        pass
    else:
        return values, offset + 1 + np.arange(len(body)), body
    kept, numbers, strings = [], [], []
    for i, line in enumerate(body):
        s = line.strip()
        line_no = offset + 1 + i
        if not s:
            continue
        if s.startswith("#"):
            _parse_comment(s[1:], line_no, source, settings)
            continue
        try:
            kept.append(_number(s, ticks))
        except (ValueError, OverflowError):
            what = "an integer tick count" if ticks else "a number [s]"
            fields = [f for f in s.replace(";", ",").replace("\t", ",").split(",") if f.strip()]
            hint = " (one timestamp a line, one column)" if len(fields) > 1 else ""
            if ticks and not hint:
                try:
                    float(s)
                    hint = " (the file says its values are counter ticks)"
                except ValueError:
                    pass
            cut = "" if i < len(body) - 1 else " (the last line: truncated file?)"
            raise ValueError(
                f"{source}: line {line_no}: {_clip(s)} is not {what}{hint}{cut}"
            ) from None
        numbers.append(line_no)
        strings.append(s)
    dtype = np.int64 if ticks else np.float64
    return np.array(kept, dtype=dtype), np.array(numbers, dtype=np.int64), strings


def _check_cut(raw, line_numbers: np.ndarray, source: str) -> None:
    last = str(raw[-1]).strip()
    before = [len(str(s).strip()) for s in raw[-1 - _CUT_WINDOW : -1]]
    if before and len(last) < min(before):
        raise ValueError(
            f"{source}: line {int(line_numbers[-1])}: {_clip(last)} looks cut off: the file ends "
            "without a newline and this line is shorter than the lines before it (truncated "
            "file?)"
        )


_INDEX_HEADERS = frozenset({"index", "line", "pulse", "n", "k", "#", "sample"})


def _fields(header: str) -> list[str]:
    for delimiter in (",", ";", "\t"):
        if delimiter in header:
            return [f.strip().strip('"').strip("'") for f in header.split(delimiter)]
    return [header.strip().strip('"').strip("'")]


def _delimiter(header: str) -> str | None:
    return next((d for d in (",", ";", "\t") if d in header), None)


def _read_columns(
    lines, header_at: int, names, settings, source: str, channel, clock_hz=None
) -> Recording:
    """Columns under a header of names: edge times, ticks or sampled channels."""
    from .read_channels import Channel, file_properties, recording_from_channels

    if len(set(names)) != len(names) or not all(names):
        raise ValueError(
            f"{source}: line {header_at + 1}: column names {_clip(str(names), 80)} must be "
            "unique and not empty"
        )
    table, numbers = _table(lines, header_at, names, settings, source)
    meta = settings["metadata"]
    scalars = {k: meta.pop(k) for k in ("sample_rate_hz", "start_time_s") if k in meta}
    props = file_properties(scalars, source)
    lowered = [n.lower() for n in names]
    seconds = [k for k, n in enumerate(lowered) if n in _SECONDS_HEADERS]
    ticks = [k for k, n in enumerate(lowered) if n in _TICKS_HEADERS]
    data = [
        k
        for k, n in enumerate(lowered)
        if k not in seconds and k not in ticks and n not in _INDEX_HEADERS
    ]
    rate, start = _sample_rate(table, names, numbers, props, seconds, data, source)
    sampled = rate is not None and bool(data)

    def line_of(k: int) -> str:
        return f"line {numbers[k]}"

    channels = []
    for k, name in enumerate(names):
        column = table[:, k]
        if k in ticks:
            whole = column == np.rint(column)
            if np.isfinite(column).all() and whole.all() and np.abs(column).max() < 2**53:
                column = column.astype(np.int64)
        if sampled and k in data:
            channels.append(
                Channel(name, lambda c=column: c, column.size, sample_rate=rate, start_time=start)
            )
        else:
            channels.append(Channel(name, lambda c=column: c, column.size, where=line_of))
    if channel is None and not sampled:
        edge_columns = seconds + ticks
        if len(edge_columns) > 1:
            raise ValueError(
                f"{source}: columns {', '.join(names[k] for k in edge_columns)} are all edge "
                "times or ticks: choose one with --channel"
            )
        if edge_columns:
            channel = names[edge_columns[0]]
    if channel is None and not sampled and data:
        raise ValueError(
            f"{source}: line {header_at + 1}: columns {', '.join(names)}: none is named for "
            "edge times ('time_s') or ticks ('ticks'), and no '# sample_rate_hz=...' says they "
            "are sampled channels: choose one with --channel"
        )
    properties = {"ppr": settings["ppr"], "clock_hz": settings["clock"], "metadata": meta}
    return recording_from_channels(
        channels,
        source,
        "a CSV file",
        selection=channel,
        properties=properties,
        clock_hz=clock_hz,
    )


def _table(lines, header_at: int, names, settings, source: str):
    """The values under the header as a table (rows x columns) and each row's line number;
    comment lines among them parsed into ``settings``."""
    import re

    delimiter = _delimiter(lines[header_at])
    rows, numbers = [], []
    for i in range(header_at + 1, len(lines)):
        s = lines[i].strip()
        if not s:
            continue
        if s.startswith("#"):
            _parse_comment(s[1:], i + 1, source, settings)
            continue
        rows.append(s)
        numbers.append(i + 1)
    if not rows:
        raise ValueError(f"{source}: holds no pulses (no value after line {header_at + 1})")
    try:
        table = np.loadtxt(
            rows, delimiter=delimiter, dtype=np.float64, ndmin=2, comments=None, encoding=None
        )
    except ValueError as error:
        text = " ".join(str(error).split())
        found = re.search(r"row (\d+)", text)
        text = text if len(text) <= 120 else f"{text[:100]}..."
        where = f"line {numbers[int(found.group(1)) - 1]}: " if found else ""
        raise ValueError(
            f"{source}: {where}not {len(names)} numbers ({', '.join(names)}) ({text})"
        ) from None
    if table.shape[1] != len(names):
        raise ValueError(
            f"{source}: line {numbers[0]}: {table.shape[1]} values under {len(names)} column "
            f"names ({', '.join(names)})"
        )
    return table, numbers


def _sample_rate(table, names, numbers, props, seconds, data, source: str):
    """The sampled channels' rate [Hz] and start [s]: the file's ``# sample_rate_hz=`` or a
    constant step of its time column; None for edge times."""
    rate = props.get("sample_rate_hz")
    start = props.get("start_time_s", 0.0)
    if data and rate is None and seconds:
        t = table[:, seconds[0]]
        step = np.diff(t)
        if step.size == 0 or not (np.median(step) > 0):
            raise ValueError(f"{source}: column {names[seconds[0]]!r}: sample times must increase")
        typical = float(np.median(step))
        off = np.abs(step - typical) > 1e-3 * typical
        if off.any():
            k = int(np.argmax(off)) + 1
            raise ValueError(
                f"{source}: line {numbers[k]}: column {names[seconds[0]]!r} is not sampled "
                f"at a constant rate ({float(step[k - 1])!r} s after a step of {typical!r} s); "
                "give '# sample_rate_hz=...' if it is"
            )
        rate, start = 1.0 / typical, float(t[0])
    return rate, start
