"""The encoder recording: rising-edge times of the carrier encoder, validated.

:class:`PulseRecording` is what every reader
(:func:`planetias.scenarios.recordings.recording_io.read_recording`) returns, and the checks here
are the
ones they share: timestamps finite, non-negative, strictly increasing and within
:data:`LONGEST_RECORD_S`; tick counts whole; a positive clock and ppr. Every problem is a
one-line ``ValueError`` naming the source and the place. ``Recording`` is its older name, kept
for the readers; the recording a user holds is the face's :class:`planetias.Recording`, which
wraps one in ``.data``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["LONGEST_RECORD_S", "MOST_LINES", "MOST_VALUES", "PulseRecording", "Recording"]

#: Latest timestamp accepted [s] (317 years: Unix time fits; 1e300 does not).
LONGEST_RECORD_S = 1e10

#: Most values read from one array or channel of a file (2 GB of float64).
MOST_VALUES = 2**28

#: Most lines per revolution accepted (per-line arrays of the IAS tools are this long).
MOST_LINES = 2**24


@dataclass(frozen=True, eq=False)
class PulseRecording:
    """Rising-edge times of the carrier encoder, as a reader returns them.

    Attributes
    ----------
    pulse_times : ndarray, shape (n,)
        Edge times [s], finite, non-negative, strictly increasing, at least 2.
    ppr : int or None
        Pulses per revolution, when the file (or the caller) says.
    clock_frequency : float or None
        Counter clock [Hz] when the file held counter ticks (then ``ticks`` holds them).
    source : str
        Where the recording came from (a path, or a description).
    metadata : dict
        Anything else the file carried (plain JSON data).
    ticks : ndarray of int64 or None
        The counter values, exactly as recorded, when ``clock_frequency`` is given
        (``pulse_times = ticks / clock_frequency``). Use them for the elapsed-time IAS: tick
        differences are exact integers.
    """

    pulse_times: np.ndarray
    ppr: int | None = None
    clock_frequency: float | None = None
    source: str = "<recording>"
    metadata: dict = field(default_factory=dict)
    ticks: np.ndarray | None = None

    def __post_init__(self) -> None:
        times = np.asarray(self.pulse_times, dtype=np.float64)
        if times.ndim != 1:
            raise ValueError(f"{self.source}: pulse_times must be 1-D, got shape {times.shape}")
        _check_timestamps(times, self.source, lambda k: f"pulse_times[{k}]")
        object.__setattr__(self, "pulse_times", times)
        if self.ppr is not None and (
            isinstance(self.ppr, bool)
            or int(self.ppr) != self.ppr
            or not 1 <= self.ppr <= MOST_LINES
        ):
            raise ValueError(f"{self.source}: ppr={self.ppr!r} must be a positive integer")
        if (self.ticks is None) != (self.clock_frequency is None):
            raise ValueError(
                f"{self.source}: ticks and clock_frequency come together "
                f"(got ticks={'set' if self.ticks is not None else None}, "
                f"clock_frequency={self.clock_frequency!r})"
            )
        if self.clock_frequency is not None:
            clock = float(self.clock_frequency)
            if not (math.isfinite(clock) and clock > 0):
                raise ValueError(f"{self.source}: clock_frequency={clock!r} must be > 0 [Hz]")
            ticks = np.asarray(self.ticks)
            if not np.issubdtype(ticks.dtype, np.integer) or ticks.shape != times.shape:
                raise ValueError(
                    f"{self.source}: ticks must be integers of the shape of pulse_times "
                    f"{times.shape}, got {ticks.dtype} {ticks.shape}"
                )
            object.__setattr__(self, "ticks", ticks.astype(np.int64, copy=False))
            object.__setattr__(self, "clock_frequency", clock)

    @property
    def n_pulses(self) -> int:
        """Number of rising edges."""
        return int(self.pulse_times.size)

    @property
    def duration(self) -> float:
        """Time from the first to the last edge [s]."""
        return float(self.pulse_times[-1] - self.pulse_times[0])

    @property
    def counter_values(self) -> tuple[np.ndarray, float | None]:
        """``(ticks, clock_hz)`` when recorded as ticks, else ``(pulse_times, None)``: what
        :func:`~planetias.diagnostics.ias_from_pulse_times` takes."""
        if self.ticks is not None:
            return self.ticks, self.clock_frequency
        return self.pulse_times, None


#: The readers' name for :class:`PulseRecording` (the face's ``planetias.Recording`` is
#: another class: the one users hold, which wraps a ``PulseRecording`` in ``.data``).
Recording = PulseRecording


# -- validation -------------------------------------------------------------------------------


def _check_timestamps(
    values: np.ndarray, source: str, where, raw=None, latest: float = LONGEST_RECORD_S
) -> None:
    """Finite, non-negative, strictly increasing, at least 2; ``where(k)`` names entry k."""

    def shown(k: int) -> str:
        if raw is None:
            return repr(float(values[k]))
        text = str(raw[k]).strip()
        return repr(text) if len(text) <= 40 else f"{text[:40]!r}... ({len(text)} characters)"

    if values.size == 0:
        raise ValueError(f"{source}: holds no pulses")
    finite = np.isfinite(values)
    if not finite.all():
        k = int(np.argmin(finite))
        raise ValueError(f"{source}: {where(k)}: {shown(k)} is not a finite timestamp")
    negative = values < 0
    if negative.any():
        k = int(np.argmax(negative))
        raise ValueError(
            f"{source}: {where(k)}: {shown(k)} is negative (timestamps count from the start of "
            "the recording)"
        )
    if values.size < 2:
        raise ValueError(f"{source}: holds {values.size} pulse; at least 2 are needed")
    late = values > latest
    if late.any():
        k = int(np.argmax(late))
        raise ValueError(
            f"{source}: {where(k)}: {shown(k)} is later than {LONGEST_RECORD_S:g} s: not a "
            "timestamp of a recording (count from its start)"
        )
    bad = np.diff(values) <= 0
    if bad.any():
        k = int(np.argmax(bad)) + 1
        raise ValueError(
            f"{source}: {where(k)}: {shown(k)} is not greater than the pulse before it "
            f"({where(k - 1)}: {shown(k - 1)}): timestamps must increase"
        )


def _check_ticks_array(ticks: np.ndarray, source: str, name: str) -> np.ndarray:
    if ticks.ndim != 1:
        raise ValueError(f"{source}: {name} must be 1-D, got shape {ticks.shape}")
    if np.issubdtype(ticks.dtype, np.floating):
        finite = np.isfinite(ticks)
        if not finite.all():
            k = int(np.argmin(finite))
            raise ValueError(
                f"{source}: {name}[{k}]: {float(ticks[k])!r} is not a finite tick count"
            )
        whole = ticks == np.rint(ticks)
        if not whole.all():
            k = int(np.argmin(whole))
            raise ValueError(
                f"{source}: {name}[{k}]: {float(ticks[k])!r} is not an integer tick count"
            )
    elif not np.issubdtype(ticks.dtype, np.integer):
        raise ValueError(f"{source}: {name} must hold integer ticks, got dtype {ticks.dtype}")
    if np.issubdtype(ticks.dtype, np.floating) or ticks.dtype == np.uint64:
        big = np.abs(ticks.astype(np.float64)) >= 2.0**63
        if big.any():
            k = int(np.argmax(big))
            raise ValueError(
                f"{source}: {name}[{k}]: {float(ticks[k])!r} does not fit a 64-bit counter"
            )
    return ticks.astype(np.int64)


def _positive_clock(value: Any, source: str, where: str) -> float:
    if isinstance(value, bool | np.bool_):
        raise ValueError(f"{source}: {where}: clock_hz={value!r} is not a number [Hz]")
    try:
        clock = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{source}: {where}: clock_hz={value!r} is not a number [Hz]") from None
    if not (math.isfinite(clock) and clock > 0):
        raise ValueError(f"{source}: {where}: clock_hz={value!r} must be a positive number [Hz]")
    return clock


def _positive_ppr(value: Any, source: str, where: str) -> int:
    if isinstance(value, bool | np.bool_):
        raise ValueError(f"{source}: {where}: ppr={value!r} is not a whole number")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{source}: {where}: ppr={value!r} is not a whole number") from None
    if not (math.isfinite(number) and number == int(number) and number >= 1):
        raise ValueError(f"{source}: {where}: ppr={value!r} must be a positive whole number")
    if number > MOST_LINES:
        raise ValueError(
            f"{source}: {where}: ppr={value!r} is more lines than any encoder has (at most "
            f"{MOST_LINES})"
        )
    return int(number)


def _assemble(
    values: np.ndarray,
    *,
    ticks: bool,
    clock: float | None,
    ppr: int | None,
    metadata: dict,
    source: str,
    where,
    raw=None,
) -> Recording:
    """Validate parsed values and build the Recording."""
    if ticks:
        if clock is None:
            raise ValueError(
                f"{source}: holds counter ticks but no clock_hz: the counter's clock frequency "
                "[Hz] is needed to turn them into seconds (a '# clock_hz=...' line in a CSV, "
                "clock_hz in an NPZ or HDF5 file)"
            )
        _check_timestamps(
            values.astype(np.float64), source, where, raw, latest=LONGEST_RECORD_S * clock
        )
        return Recording(
            pulse_times=values / clock,
            ppr=ppr,
            clock_frequency=clock,
            source=source,
            metadata=metadata,
            ticks=values,
        )
    _check_timestamps(values, source, where, raw)
    return Recording(pulse_times=values, ppr=ppr, source=source, metadata=metadata)


def _metadata_from(value: Any, source: str) -> dict:
    if value is None:
        return {}
    from .input_files import parse_json

    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    meta = parse_json(str(value), f"{source}: metadata_json")
    if not isinstance(meta, dict):
        raise ValueError(f"{source}: metadata_json must be a JSON object")
    return meta


def _scalar(array: np.ndarray, name: str, source: str) -> Any:
    array = np.asarray(array)
    if array.size != 1:
        raise ValueError(f"{source}: {name} must be a scalar, got shape {array.shape}")
    return array.reshape(()).item()
