"""NI TDMS recordings (LabVIEW, DAQmx logging) through npTDMS.

Each channel of each group is a channel, named ``channel`` (or ``group/channel`` when two
groups share a name). A channel holds, by what the file says about it:

* a sampled signal when it has the waveform properties ``wf_increment`` [s] (and
  ``wf_start_offset`` [s]) or a ``sample_rate_hz`` property: the encoder's TTL or analog A,
  B, Z channels as DAQmx logs them;
* counter ticks when it is named ``ticks`` or holds integers, with a ``clock_hz`` property
  (of the channel, its group or the file);
* edge times [s] otherwise (``pulse_times_s``).

``ppr`` and ``metadata_json`` may be properties of the channel, group or file.
"""

from __future__ import annotations

import contextlib
import io
import logging
import math

import numpy as np

from .read_channels import Channel, file_properties, property_name, recording_from_channels
from .recording import Recording

__all__ = ["TDMS_SIGNATURE", "read_tdms"]

TDMS_SIGNATURE = b"TDSm"

#: Properties of a channel's own, not of the recording (read with the channel above).
_WAVEFORM = ("sample_rate_hz", "start_time_s")
_KIND = "a TDMS file"


def _one_line(error: BaseException) -> str:
    return f"{type(error).__name__}: {' '.join(str(error).split())}"[:200]


class _Complaints(logging.Handler):
    """npTDMS's warnings, kept instead of printed: it reads a file cut short (the last
    segment smaller than its lead-in says) as far as it goes and only logs that."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(" ".join(record.getMessage().split())[:160])


@contextlib.contextmanager
def _complaints():
    from nptdms.log import log_manager

    handler = _Complaints()
    loggers = list(log_manager.loggers.values())
    for logger in loggers:
        logger.removeHandler(log_manager.console_handler)
        logger.addHandler(handler)
    try:
        yield handler.messages
    finally:
        for logger in loggers:
            logger.removeHandler(handler)
            logger.addHandler(log_manager.console_handler)


def read_tdms(data: bytes, source: str, channel: str | None = None, clock_hz=None) -> Recording:
    """A TDMS recording from its bytes (module docstring).

    Raises
    ------
    ValueError
        Also for a file that npTDMS reads with a complaint (a segment with less data than its
        lead-in says: a file cut short), naming the complaint.
    """
    with _complaints() as messages:
        recording = _read(data, source, channel, clock_hz)
    if messages:
        raise ValueError(f"{source}: truncated or corrupt TDMS file (npTDMS: {messages[0]})")
    return recording


def _read(data: bytes, source: str, channel, clock_hz) -> Recording:
    from nptdms import TdmsFile

    try:
        tdms = TdmsFile.open(io.BytesIO(data))  # metadata only: lengths are checked first
        listing = [(g, c) for g in tdms.groups() for c in g.channels()]
        counts: dict[str, int] = {}
        for _, c in listing:
            counts[c.name] = counts.get(c.name, 0) + 1
        scalars = {k: v for k, v in tdms.properties.items() if property_name(k)}
        channels = []
        for group, item in listing:
            props = {**group.properties, **item.properties}
            named = {str(k).lower(): v for k, v in props.items()}
            scalars.update({k: v for k, v in props.items() if property_name(k)})
            name = item.name if counts[item.name] == 1 else f"{group.name}/{item.name}"
            rate, start = None, 0.0
            if "wf_increment" in props:
                step = float(props["wf_increment"])
                rate = 1.0 / step if math.isfinite(step) and step > 0 else float("nan")
                start = float(props.get("wf_start_offset", 0.0))
            elif "sample_rate_hz" in named:
                rate = float(named["sample_rate_hz"])
                start = float(named.get("start_time_s", 0.0))
            channels.append(
                Channel(
                    name,
                    lambda item=item: _values(item, source),
                    length=len(item),
                    sample_rate=rate,
                    start_time=start,
                )
            )
    except ValueError as error:
        if str(error).startswith(source):
            raise
        raise ValueError(f"{source}: truncated or corrupt TDMS file ({_one_line(error)})") from None
    except Exception as error:  # damaged files fail in the library in many ways
        raise ValueError(f"{source}: truncated or corrupt TDMS file ({_one_line(error)})") from None
    scalars = {k: v for k, v in scalars.items() if property_name(k) not in _WAVEFORM}
    properties = file_properties(scalars, source)
    return recording_from_channels(
        channels, source, _KIND, selection=channel, properties=properties, clock_hz=clock_hz
    )


def _values(item, source: str) -> np.ndarray:
    try:
        values = item[:]
    except Exception as error:  # damaged files fail in the library in many ways
        raise ValueError(
            f"{source}: truncated or corrupt TDMS file: channel {item.name!r} ({_one_line(error)})"
        ) from None
    values = np.asarray(values)
    if values.dtype.kind in "OUSMm":
        raise ValueError(
            f"{source}: channel {item.name!r} holds {values.dtype} values, not numbers"
        )
    return values
