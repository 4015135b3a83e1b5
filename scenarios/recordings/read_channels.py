"""From the channels of a file to a recording: which channel, and what it holds.

The container readers (NPZ, HDF5, MAT, TDMS, WAV, CSV columns) list a file's channels, each a
1-D array with what the file says about it, and :func:`recording_from_channels` picks one and
reads it as one of three things:

* **edge times** [s] (a channel named ``pulse_times_s`` or ``time_s``, or any floating-point
  channel picked by ``--channel``);
* **counter ticks** (named ``ticks``, or integers), with the file's ``clock_hz``;
* **a sampled channel** of a DAQ (the file gives its sample rate): the encoder's TTL or analog
  signal, whose rising edges are found at sub-sample resolution
  (:func:`planetias.diagnostics.sampled_edges.threshold_crossings`). Two or three channels,
  ``--channel A,B[,Z]``, are quadrature A/B with an optional index Z, which fixes the line
  number of the first pulse (``metadata['first_pulse_line']``).

Without ``--channel``: ``pulse_times_s`` or ``ticks`` when the file has one; else sampled
channels named ``A`` and ``B`` (and ``Z``); else a single sampled channel; else an error that
lists the channels. ``--channel`` takes a name or a 0-based index into that list.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .recording import (
    MOST_VALUES,
    Recording,
    _assemble,
    _check_ticks_array,
    _positive_clock,
    _positive_ppr,
)

__all__ = [
    "PROPERTY_NAMES",
    "Channel",
    "file_properties",
    "property_name",
    "recording_from_channels",
]

#: Scalars a file may carry besides its channels (their names matched without regard to case).
PROPERTY_NAMES = ("ppr", "clock_hz", "metadata_json", "sample_rate_hz", "start_time_s")


def property_name(name: Any) -> str | None:
    """The property a file's variable or attribute ``name`` is (``PPR``, ``Clock_Hz``: case
    does not matter), or None."""
    lowered = str(name).lower()
    return lowered if lowered in PROPERTY_NAMES else None


_EDGE_NAMES = ("pulse_times_s", "time_s")

#: Largest sample magnitude taken (a DAQ's volts or counts; beyond it sums would overflow).
_LARGEST_SAMPLE = 1e100
_TICK_NAMES = ("ticks",)


@dataclass(frozen=True)
class Channel:
    """One channel of a file, not yet loaded.

    Attributes
    ----------
    name : str
        As the file names it (or its index as text when it has no name).
    load : callable
        Returns the values as a 1-D array; may raise ``ValueError`` (one line).
    length : int or None
        Number of values when known before loading (checked against :data:`MOST_VALUES`).
    sample_rate : float or None
        Sample rate [Hz] of a sampled channel; None for edge times or ticks.
    start_time : float
        Time of the first sample of a sampled channel [s].
    where : callable or None
        ``where(k)`` names value ``k`` in messages (default ``"name[k]"``).
    """

    name: str
    load: Callable[[], np.ndarray]
    length: int | None = None
    sample_rate: float | None = None
    start_time: float = 0.0
    where: Callable[[int], str] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", printable(self.name))  # it goes into messages


def file_properties(scalars: dict[str, Any], source: str) -> dict[str, Any]:
    """``ppr``, ``clock_hz``, ``metadata`` (dict), ``sample_rate_hz`` and ``start_time_s`` from
    the scalars a file carries (each checked; absent ones left out)."""
    from .recording import _metadata_from, _scalar

    out: dict[str, Any] = {}
    found: dict[str, Any] = {}
    for key, value in scalars.items():
        name = property_name(key)
        if name is not None and value is not None:
            if name in found:
                raise ValueError(
                    f"{source}: {name} is given twice (as {found[name][0]!r} and {key!r})"
                )
            found[name] = (key, value)
    for name in PROPERTY_NAMES:
        if name not in found:
            continue
        value = _scalar(np.asarray(found[name][1]), name, source)
        if name == "metadata_json":
            out["metadata"] = _metadata_from(value, source)
        elif name == "ppr":
            out["ppr"] = _positive_ppr(value, source, "ppr")
        elif name == "clock_hz":
            out["clock_hz"] = _positive_clock(value, source, "clock_hz")
        else:
            try:
                number = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"{source}: {name}={value!r} is not a number") from None
            if not math.isfinite(number) or number < 0 or (name == "sample_rate_hz" and not number):
                raise ValueError(f"{source}: {name}={value!r} must be a positive number")
            out[name] = number
    return out


def settled_clock(said: float | None, given: float | None, source: str) -> float | None:
    """The counter clock [Hz]: the file's, else ``--clock-hz`` (which must agree with it)."""
    if given is None:
        return said
    given = _positive_clock(given, source, "--clock-hz")
    if said is not None and said != given:
        raise ValueError(
            f"{source}: the file says clock_hz={said!r} but --clock-hz {given!r} was given: the "
            "counter's clocks disagree"
        )
    return given


def _parse_selection(selection: str, channels: list[Channel], source: str) -> list[Channel | None]:
    items = [s.strip() for s in selection.split(",")]
    if not 1 <= len(items) <= 3 or not items[0]:
        raise ValueError(
            f"{source}: --channel {selection!r} must be NAME|INDEX, or A,B[,Z] for quadrature "
            "channels with an index"
        )
    by_name = {c.name: c for c in channels}
    by_lower = {c.name.lower(): c for c in channels}
    picked: list[Channel | None] = []
    for item in items:
        if not item:
            picked.append(None)
        elif item in by_name:
            picked.append(by_name[item])
        elif item.lower() in by_lower:
            picked.append(by_lower[item.lower()])
        elif item.lstrip("-").isdigit():
            k = int(item)
            if not 0 <= k < len(channels):
                raise ValueError(
                    f"{source}: --channel {item}: no channel {k}; the file holds "
                    f"{len(channels)} ({_names(channels)})"
                )
            picked.append(channels[k])
        else:
            raise ValueError(
                f"{source}: --channel {item!r}: no such channel; the file holds {_names(channels)}"
            )
    chosen = [c for c in picked if c is not None]
    if len({id(c) for c in chosen}) != len(chosen):
        raise ValueError(
            f"{source}: --channel {selection!r} names one channel twice: A,B[,Z] are three "
            "different channels"
        )
    return picked


def printable(name: str) -> str:
    """A name from a file, safe in a one-line message (control characters as ``?``)."""
    return "".join(ch if ch.isprintable() else "?" for ch in str(name))[:80]


def _names(channels: list[Channel]) -> str:
    shown = ", ".join(f"{k}: {printable(c.name)}" for k, c in enumerate(channels[:12]))
    more = f", ... ({len(channels)} in all)" if len(channels) > 12 else ""
    return (shown + more) or "no channels"


def _default(channels: list[Channel], source: str, kind: str) -> list[Channel | None]:
    names = {c.name.lower(): c for c in channels}
    edges = [names[n] for n in (*_EDGE_NAMES[:1], *_TICK_NAMES) if n in names]
    if len(edges) == 2:
        raise ValueError(f"{source}: holds both pulse_times_s and ticks; keep one")
    if edges:
        return edges
    sampled = [c for c in channels if c.sample_rate is not None]
    by_name = {c.name.lower(): c for c in sampled}
    if "a" in by_name and "b" in by_name:
        return [by_name["a"], by_name["b"], by_name.get("z")]
    if len(sampled) == 1:
        return sampled
    shown = ", ".join(sorted(printable(c.name) for c in channels)) or "nothing"
    raise ValueError(
        f"{source}: {kind} without 'pulse_times_s' or 'ticks' (it holds {shown}): choose a "
        "channel with --channel NAME|INDEX"
    )


def _loaded(channel: Channel, source: str) -> np.ndarray:
    from .reader_guard import expect_values

    if channel.length is not None and channel.length > MOST_VALUES:
        raise ValueError(
            f"{source}: channel {channel.name!r} holds {channel.length} values, more than the "
            f"{MOST_VALUES} a recording may hold"
        )
    if channel.length is not None:
        expect_values(channel.length)  # a compressed file may hold far more than its size
    values = np.asarray(channel.load())
    if values.ndim != 1:
        values = np.squeeze(values)
        if values.ndim != 1:
            raise ValueError(
                f"{source}: {channel.name} must be 1-D (a channel), got shape {values.shape}"
            )
    if values.size > MOST_VALUES:
        raise ValueError(
            f"{source}: channel {channel.name!r} holds {values.size} values, more than the "
            f"{MOST_VALUES} a recording may hold"
        )
    return values


def recording_from_channels(
    channels: list[Channel],
    source: str,
    kind: str,
    *,
    selection: str | None = None,
    properties: dict[str, Any] | None = None,
    clock_hz: float | None = None,
) -> Recording:
    """The recording held by the chosen channel(s) of a file (module docstring).

    Parameters
    ----------
    channels : list of Channel
        The file's channels, in its order (``--channel INDEX`` counts in it).
    source : str
        The file, for messages.
    kind : str
        What the file is ("an NPZ archive", ...), for messages.
    selection : str, optional
        ``--channel``: ``NAME|INDEX`` or ``A,B[,Z]``.
    properties : dict, optional
        What the file says besides: ``ppr``, ``clock_hz``, ``metadata`` (dict).
    clock_hz : float, optional
        ``--clock-hz``: the counter's clock of a file of ticks that does not say it (it must
        agree when the file does).

    Raises
    ------
    ValueError
        One line naming the file, the channel and the value or sample.
    """
    props = dict(properties or {})
    metadata = dict(props.get("metadata") or {})
    ppr = props.get("ppr")
    ppr = None if ppr is None else _positive_ppr(ppr, source, "ppr")
    clock = props.get("clock_hz")
    clock = None if clock is None else _positive_clock(clock, source, "clock_hz")
    clock = settled_clock(clock, clock_hz, source)
    picked = (
        _default(channels, source, kind)
        if selection is None
        else _parse_selection(selection, channels, source)
    )
    if len(picked) == 1:
        (channel,) = picked
        if channel.sample_rate is None:
            return _edge_channel(channel, source, ppr, clock, metadata)
        return _sampled(channel, None, None, source, ppr, metadata)
    a, b = picked[0], picked[1]
    z = picked[2] if len(picked) > 2 else None
    for c in (a, b, z):
        if c is not None and c.sample_rate is None:
            raise ValueError(
                f"{source}: channel {c.name!r} is not a sampled channel (the file gives it no "
                "sample rate): A,B[,Z] must be sampled channels"
            )
    return _sampled(a, b, z, source, ppr, metadata)


def _edge_channel(channel: Channel, source, ppr, clock, metadata) -> Recording:
    values = _loaded(channel, source)
    name = channel.name
    ticks = name.lower() in _TICK_NAMES or (
        name.lower() not in _EDGE_NAMES and np.issubdtype(values.dtype, np.integer)
    )

    def where(k: int) -> str:
        return channel.where(k) if channel.where is not None else f"{name}[{k}]"

    if ticks:
        values = _check_ticks_array(values, source, name)
    elif not np.issubdtype(values.dtype, np.floating):
        raise ValueError(f"{source}: {name} must hold numbers [s], got dtype {values.dtype}")
    else:
        with np.errstate(invalid="ignore", over="ignore"):  # non-finite is refused later
            values = values.astype(np.float64)
    return _assemble(
        values,
        ticks=ticks,
        clock=clock,
        ppr=ppr,
        metadata=metadata,
        source=source,
        where=where,
    )


def _samples(channel: Channel, source: str) -> np.ndarray:
    values = _loaded(channel, source)
    if values.dtype == np.bool_:
        values = values.astype(np.float64)
    if not np.issubdtype(values.dtype, np.number) or np.iscomplexobj(values):
        raise ValueError(
            f"{source}: channel {channel.name!r} must hold real samples, got dtype {values.dtype}"
        )
    with np.errstate(invalid="ignore", over="ignore"):  # NaN and overflow are refused below
        values = values.astype(np.float64)
    finite = np.isfinite(values)
    if not finite.all():
        k = int(np.argmin(finite))
        raise ValueError(
            f"{source}: channel {channel.name!r}: sample {k}: {float(values[k])!r} is not finite"
        )
    huge = np.abs(values) > _LARGEST_SAMPLE
    if huge.any():
        k = int(np.argmax(huge))
        raise ValueError(
            f"{source}: channel {channel.name!r}: sample {k}: {float(values[k])!r} is beyond "
            f"{_LARGEST_SAMPLE:g}: not a sampled signal"
        )
    return values


def _sampled(a: Channel, b, z, source, ppr, metadata) -> Recording:
    from planetias.diagnostics.sampled_edges import quadrature_edges, rising_edges

    fs = a.sample_rate
    if not (math.isfinite(fs) and fs > 0):
        raise ValueError(f"{source}: channel {a.name!r}: sample rate {fs!r} Hz must be positive")
    for other in (b, z):
        if other is not None and other.sample_rate != fs:
            raise ValueError(
                f"{source}: channels {a.name!r} and {other.name!r} have different sample rates "
                f"({fs!r} and {other.sample_rate!r} Hz)"
            )
    start = float(a.start_time)
    if not (math.isfinite(start) and start >= 0):
        raise ValueError(f"{source}: channel {a.name!r}: start time {start!r} s must be >= 0")
    x = _samples(a, source)
    names = [a.name]
    lengths = {a.name: x.size}
    first_line = None
    try:
        if b is None and z is None:
            edges = rising_edges(x, fs)
            direction = 1
        else:
            y = _samples(b, source) if b is not None else None
            zi = _samples(z, source) if z is not None else None
            for c, v in ((b, y), (z, zi)):
                if c is not None:
                    names.append(c.name)
                    lengths[c.name] = v.size
            if len(set(lengths.values())) > 1:
                raise ValueError(f"the channels differ in length ({lengths})")
            if y is None:
                edges = rising_edges(x, fs)
                direction = 1
                if zi is not None and np.ptp(zi) > 0:
                    index = rising_edges(zi, fs)
                    before = int(np.searchsorted(edges, index[0])) if index.size else None
                    first_line = None if before is None else -before
            else:
                decoded = quadrature_edges(x, y, fs, index=zi)
                if not decoded.monotonic:
                    k = int(np.argmax(decoded.direction != decoded.direction[0]))
                    sample = int(decoded.times[k] * fs)
                    raise ValueError(
                        f"the shaft turns the other way at sample {sample} (t = "
                        f"{start + decoded.times[k]:.9g} s): the elapsed-time IAS needs one "
                        "direction; cut the recording there"
                    )
                edges = decoded.times
                direction = int(decoded.direction[0]) if decoded.direction.size else 1
                first_line = decoded.first_line
                if ppr is None and decoded.index_times.size >= 2:
                    lines = np.diff(np.searchsorted(edges, decoded.index_times))
                    if lines.size and (lines == lines[0]).all() and lines[0] > 0:
                        ppr = int(lines[0])  # the index says it
                if direction < 0 and first_line is not None:
                    first_line = -first_line
    except ValueError as error:
        shown = "/".join(names)
        raise ValueError(f"{source}: channel {shown!r}: {error}") from None
    if edges.size < 2:
        raise ValueError(
            f"{source}: channel {'/'.join(names)!r}: {edges.size} rising edge(s) in {x.size} "
            "samples; at least 2 are needed (is it the encoder's channel?)"
        )
    sampled = {"channels": names, "sample_rate_hz": fs, "start_time_s": start}
    meta = {**metadata, "sampled": sampled}
    if direction < 0:
        sampled["direction"] = -1
    if first_line is not None:
        meta["first_pulse_line"] = int(first_line % ppr) if ppr is not None else int(first_line)
    return _assemble(
        start + edges,
        ticks=False,
        clock=None,
        ppr=ppr,
        metadata=meta,
        source=source,
        where=lambda k: f"channel {a.name!r} edge {k}",
    )
