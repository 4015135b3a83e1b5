"""Writing recordings in every format the readers take: edge times, ticks, or sampled channels.

``planetias record --format tdms|mat|mat73|wav|csv|npz|h5`` calls :func:`recording_bytes`;
each layout is the one its reader documents, so every reader is tested on the pulse trains it
reads back. Edge times and ticks are written exactly (CSV seconds with 17 significant digits in
a fixed width, so a cut last line still shows); the sampled forms (:class:`SampledForm`) hold
the A/B/Z channels a DAQ would have sampled (:func:`planetias.diagnostics.encoder_channels`).
"""

from __future__ import annotations

import io
import json
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .recording import Recording

__all__ = ["FORMATS", "FORMAT_NAMES", "SampledForm", "format_of", "recording_bytes", "sampled_form"]

#: Format by file suffix (lower case).
FORMATS = {
    ".csv": "csv",
    ".npz": "npz",
    ".h5": "hdf5",
    ".hdf5": "hdf5",
    ".mat": "mat",
    ".tdms": "tdms",
    ".wav": "wav",
}

#: ``--format`` names and the format each means.
FORMAT_NAMES = {
    "csv": "csv",
    "npz": "npz",
    "h5": "hdf5",
    "hdf5": "hdf5",
    "mat": "mat",
    "mat73": "mat73",
    "tdms": "tdms",
    "wav": "wav",
}

_CHANNEL_NAMES = ("A", "B", "Z")


@dataclass(frozen=True, eq=False)
class SampledForm:
    """A recording as a DAQ's sampled A/B/Z channels.

    Attributes
    ----------
    channels : ndarray, shape (3, n)
        A, B, Z [V].
    sample_rate : float
        [Hz].
    start_time : float
        Time of the first sample [s].
    kind : str
        ``"ttl"`` or ``"sine"``.
    """

    channels: np.ndarray
    sample_rate: float
    start_time: float
    kind: str


def sampled_form(
    recording: Recording,
    sample_rate: float,
    *,
    kind: str = "ttl",
    noise: float = 0.0,
    rise_time: float = 0.0,
    seed: int = 0,
) -> SampledForm:
    """The channels a DAQ at ``sample_rate`` would have sampled from ``recording``'s encoder.

    The index Z pulses at line 0; the first edge is line ``metadata['first_pulse_line']``
    (default 0), so that a reader finds that line number back from Z.
    """
    from planetias.diagnostics.encoder_signals import encoder_channels

    if recording.ppr is None:
        raise ValueError(f"{recording.source}: a sampled form needs the encoder's ppr")
    first = int(recording.metadata.get("first_pulse_line", 0))
    channels, start = encoder_channels(
        recording.pulse_times,
        recording.ppr,
        sample_rate,
        kind=kind,
        noise=noise,
        rise_time=rise_time,
        first_line=first,
        index_line=0,
        seed=seed,
    )
    return SampledForm(channels, float(sample_rate), float(start), kind)


def format_of(path) -> str:
    """The format of a recording file from its suffix; ValueError for an unknown one."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise ValueError(
            f"{path}: unknown recording suffix {suffix or '(none)'!r}; use one of "
            f"{', '.join(FORMATS)}"
        )
    return FORMATS[suffix]


def _content(recording: Recording, sampled: SampledForm | None):
    """Channels (name -> array) and properties (name -> scalar) of a recording."""
    meta = json.dumps(recording.metadata, allow_nan=False, default=str)
    props: dict[str, Any] = {"metadata_json": meta}
    if recording.ppr is not None:
        props["ppr"] = np.int64(recording.ppr)
    if sampled is not None:
        channels = dict(zip(_CHANNEL_NAMES, sampled.channels, strict=True))
        props.update(
            sample_rate_hz=np.float64(sampled.sample_rate),
            start_time_s=np.float64(sampled.start_time),
        )
    elif recording.ticks is not None:
        channels = {"ticks": recording.ticks}
        props["clock_hz"] = np.float64(recording.clock_frequency)
    else:
        channels = {"pulse_times_s": recording.pulse_times}
    return channels, props


def recording_bytes(recording: Recording, fmt: str, sampled: SampledForm | None = None) -> bytes:
    """The file contents of ``recording`` in format ``fmt`` (a value of :data:`FORMAT_NAMES`).

    Parameters
    ----------
    recording : Recording
    fmt : str
        ``"csv"``, ``"npz"``, ``"hdf5"``, ``"mat"`` (v5), ``"mat73"`` (HDF5-based),
        ``"tdms"`` or ``"wav"`` (sampled only).
    sampled : SampledForm, optional
        Write these channels instead of the edge times or ticks.
    """
    writers = {
        "csv": _csv,
        "npz": _npz,
        "hdf5": _hdf5,
        "mat": _mat,
        "mat73": _mat73,
        "tdms": _tdms,
        "wav": _wav,
    }
    if fmt not in writers:
        raise ValueError(f"{fmt=} is not one of {sorted(writers)}")
    if fmt == "wav" and sampled is None:
        raise ValueError("a WAV recording holds sampled channels: give a sample rate")
    channels, props = _content(recording, sampled)
    return writers[fmt](channels, props, recording, sampled)


def _csv(channels, props, recording, sampled) -> bytes:
    head = [
        "# planetias encoder recording: carrier "
        + ("encoder channels sampled by a DAQ" if sampled else "rising-edge times"),
        f"# metadata={props['metadata_json']}",
    ]
    if recording.ppr is not None:
        head.append(f"# ppr={recording.ppr}")
    if sampled is not None:
        head += [
            f"# sample_rate_hz={sampled.sample_rate!r}",
            f"# start_time_s={sampled.start_time!r}",
            ",".join(channels),
        ]
        rows = np.column_stack(list(channels.values()))
        buffer = io.StringIO()
        np.savetxt(buffer, rows, fmt="%.9e", delimiter=",")
        return ("\n".join(head) + "\n" + buffer.getvalue()).encode("utf-8")
    if recording.ticks is not None:
        head += [f"# clock_hz={recording.clock_frequency!r}", "ticks"]
        body = map(str, recording.ticks.tolist())
    else:
        head.append("time_s")
        # 17 significant digits round-trip a float64 exactly; the width never changes
        body = map("{:.16e}".format, recording.pulse_times.tolist())
    return ("\n".join([*head, *body]) + "\n").encode("utf-8")


def _npz(channels, props, recording, sampled) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **channels, **{k: np.array(v) for k, v in props.items()})
    return buffer.getvalue()


def _hdf5(channels, props, recording, sampled) -> bytes:
    import h5py

    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as handle:
        for name, values in channels.items():
            dataset = handle.create_dataset(name, data=values)
        target = handle if sampled is not None else dataset
        for key, value in props.items():
            target.attrs[key] = value
    return buffer.getvalue()


def _mat(channels, props, recording, sampled) -> bytes:
    import scipy.io

    buffer = io.BytesIO()
    scipy.io.savemat(buffer, {**channels, **props}, oned_as="column")
    return buffer.getvalue()


_MATLAB_CLASS = {"f": "double", "i": "int64", "u": "uint64"}


def _mat73(channels, props, recording, sampled) -> bytes:
    import h5py

    buffer = io.BytesIO()
    with h5py.File(buffer, "w", userblock_size=512) as handle:
        for name, value in {**channels, **props}.items():
            if isinstance(value, str):
                data = np.frombuffer(value.encode("utf-16-le"), dtype="<u2")[:, None]
                cls = "char"
            else:
                data = np.atleast_1d(np.asarray(value))[:, None]  # MATLAB's column vector
                cls = _MATLAB_CLASS[data.dtype.kind]
            dataset = handle.create_dataset(name, data=data)
            dataset.attrs["MATLAB_class"] = np.bytes_(cls)
            if cls == "char":
                dataset.attrs["MATLAB_int_decode"] = np.int32(2)
    data = bytearray(buffer.getvalue())
    header = b"MATLAB 7.3 MAT-file, Platform: planetias, Created by: planetias record"
    data[:128] = header.ljust(116, b" ") + b"\x00" * 8 + b"\x00\x02IM"
    return bytes(data)


def _tdms(channels, props, recording, sampled) -> bytes:
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    root_props = {"metadata_json": props["metadata_json"]}
    if "ppr" in props:
        root_props["ppr"] = int(props["ppr"])
    objects: list = [RootObject(properties=root_props), GroupObject("encoder")]
    for name, values in channels.items():
        channel_props: dict[str, Any] = {}
        if sampled is not None:
            channel_props = {
                "wf_increment": 1.0 / sampled.sample_rate,
                "wf_start_offset": sampled.start_time,
                "wf_samples": int(values.size),
            }
        elif name == "ticks":
            channel_props = {"clock_hz": float(props["clock_hz"])}
        objects.append(ChannelObject("encoder", name, values, properties=channel_props))
    buffer = io.BytesIO()
    with TdmsWriter(buffer) as writer:
        writer.write_segment(objects)
    return buffer.getvalue()


def _wav(channels, props, recording, sampled) -> bytes:
    import scipy.io.wavfile

    rate = sampled.sample_rate
    if rate != int(rate) or not 1 <= rate < 2**32:
        raise ValueError(f"a WAV file needs a whole sample rate in Hz below 2**32, got {rate!r}")
    buffer = io.BytesIO()
    samples = np.column_stack(list(channels.values())).astype(np.float32)
    scipy.io.wavfile.write(buffer, int(rate), samples)
    info = {
        "ppr": None if recording.ppr is None else int(recording.ppr),
        "start_time_s": sampled.start_time,
        "metadata": recording.metadata,
    }
    text = json.dumps(info, allow_nan=False, default=str).encode("utf-8") + b"\x00"
    if len(text) % 2:
        text += b"\x00"
    sub = b"ICMT" + struct.pack("<I", len(text)) + text
    chunk = b"LIST" + struct.pack("<I", 4 + len(sub)) + b"INFO" + sub
    data = bytearray(buffer.getvalue()) + chunk
    data[4:8] = struct.pack("<I", len(data) - 8)
    return bytes(data)
