"""Property-based hardening of every recording reader (Hypothesis).

Generated files (raw bytes behind each format's signature, CSV text, damaged valid files of
every format and form, and NPZ/HDF5/MAT/WAV/TDMS files of arbitrary arrays and properties)
must give either a Recording or a one-line ValueError naming the file, and through
``planetias ias`` exit 0 or 2 with one line on stderr, never a traceback or an internal error.

The normal suite runs a few hundred examples, derandomized; ``-m slow`` runs more. Set
``PLANETIAS_FUZZ_EXAMPLES=N`` (examples per strategy) and ``PLANETIAS_FUZZ_REPORT=FILE`` to run
many and write the counts and the slowest refusal to FILE (JSON); the time is measured, not
asserted (speed is no unit test's business).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import struct
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.io
import scipy.io.wavfile
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from planetias.cli import main
from planetias.scenarios.recordings.recording import Recording
from planetias.scenarios.recordings.recording_io import read_recording
from planetias.scenarios.recordings.write_formats import SampledForm, recording_bytes, sampled_form

FOLDER = Path(tempfile.mkdtemp(prefix="planetias-fuzz-"))
STATS: dict = {
    "files": 0,
    "recordings": 0,
    "refused": 0,
    "slowest_refusal_s": 0.0,
    "slowest_read_s": 0.0,
    "slowest_ias_command_s": 0.0,
}

SIGNATURES = [
    b"",
    b"\x89HDF\r\n\x1a\n",
    b"PK\x03\x04",
    b"MATLAB 5.0 MAT-file",
    b"MATLAB 7.3 MAT-file",
    b"TDSm",
    b"RIFF\x00\x00\x00\x00WAVE",
    b"\x93NUMPY",
]
NAMES = ["pulse_times_s", "ticks", "A", "B", "Z", "time_s", "x"]
PROPERTIES = ["ppr", "clock_hz", "sample_rate_hz", "start_time_s"]
EXTREMES = [0.0, -1.0, 1.0, 2.0, 3.0, 50.0, 2500.0, 1e6, 8e7, 1e300, -1e300, float("nan")]


def _valid_files() -> list[bytes]:
    """Small valid files of every format and form (the seeds of the damaged ones)."""
    ppr = 50
    edges = 1e-3 + np.arange(60) * 1e-3 * (1 + 0.01 * np.sin(np.arange(60) / 5))
    seconds = Recording(edges, ppr=ppr, metadata={"first_pulse_line": 40})
    counts = np.floor(edges * 1e6).astype(np.int64)
    ticks = Recording(counts / 1e6, ppr=ppr, clock_frequency=1e6, ticks=counts)
    out = []
    for fmt in ("csv", "npz", "hdf5", "mat", "mat73", "tdms"):
        out += [recording_bytes(seconds, fmt), recording_bytes(ticks, fmt)]
    for kind in ("ttl", "sine"):
        form = sampled_form(seconds, 5e4, kind=kind, noise=0.01, seed=1)
        for fmt in ("wav", "csv", "npz", "hdf5", "mat", "mat73", "tdms"):
            out.append(recording_bytes(seconds, fmt, form))
    return out


VALID = _valid_files()


def raw_bytes():
    return st.builds(
        lambda sig, body: sig + body, st.sampled_from(SIGNATURES), st.binary(max_size=600)
    )


_TOKENS = [
    "0",
    "0.1",
    "1e-3",
    "-2",
    "nan",
    "inf",
    "1e300",
    "12345678901234567890",
    "abc",
    "time_s",
    "ticks",
    "A,B,Z",
    "time_s,A",
    "index,time_s",
    "0.5,0.1,0",
    "1;2;3",
    "# ppr=50",
    "# ppr=0",
    "# ppr=1e30",
    "# clock_hz=1e6",
    "# clock_hz=-1",
    "# sample_rate_hz=5e4",
    "# sample_rate_hz=1e-300",
    "# start_time_s=1e300",
    "# metadata={}",
    "# metadata=[",
    "",
    "\t",
    '"A","B"',
]


def csv_text():
    line = st.one_of(
        st.sampled_from(_TOKENS),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.integers(-(2**70), 2**70).map(str),
        st.text(alphabet="0123456789.,;-e#= \tAZ", max_size=20),
    )
    return st.builds(
        lambda lines, newline, end: (newline.join(lines) + (newline if end else "")).encode(),
        st.lists(line, max_size=40),
        st.sampled_from(["\n", "\r\n", "\r"]),
        st.booleans(),
    )


def damaged():
    def damage(data: bytes, how: str, at: float, value: int, span: int) -> bytes:
        i = int(at * len(data))
        if how == "cut":
            return data[:i]
        if how == "flip":
            return data[:i] + bytes([value]) + data[i + 1 :]
        if how == "insert":
            return data[:i] + bytes([value]) * span + data[i:]
        if how == "zero":
            return data[:i] + b"\x00" * span + data[i + span :]
        return data

    return st.builds(
        damage,
        st.sampled_from(VALID),
        st.sampled_from(["cut", "flip", "insert", "zero", "none"]),
        st.floats(0, 1),
        st.integers(0, 255),
        st.integers(1, 64),
    )


def _arrays():
    dtypes = st.sampled_from(
        [np.float64, np.float32, np.int64, np.int16, np.uint8, np.bool_, np.complex128]
    )
    shapes = st.one_of(
        st.tuples(st.integers(0, 80)), st.tuples(st.integers(1, 3), st.integers(1, 30))
    )
    return hnp.arrays(dtypes, shapes, elements={"allow_nan": True, "allow_infinity": True})


def _signal():
    """A plausible encoder channel: a square wave of a few lines, sometimes with defects."""
    return st.builds(
        lambda period, n, reverse: np.where((np.arange(n) // period) % 2 == 0, 0.0, 1.0)[
            :: -1 if reverse else 1
        ],
        st.integers(2, 20),
        st.integers(0, 400),
        st.booleans(),
    )


def structured():
    """NPZ, HDF5, MAT, WAV and TDMS files of arbitrary arrays and properties."""
    channels = st.dictionaries(st.sampled_from(NAMES), st.one_of(_arrays(), _signal()), max_size=4)
    props = st.dictionaries(
        st.sampled_from(PROPERTIES),
        st.one_of(st.sampled_from(EXTREMES), st.integers(-5, 2**62)),
        max_size=4,
    )
    meta = st.one_of(st.none(), st.sampled_from(['{"a": 1}', "[1]", "{", '"x"']))
    fmt = st.sampled_from(["npz", "hdf5", "mat", "wav", "tdms"])
    return st.builds(_container, fmt, channels, props, meta, st.integers(1, 2**33))


def _container(fmt, channels, props, meta, rate) -> bytes:
    buffer = io.BytesIO()
    scalars = {k: np.asarray(v) for k, v in props.items()}
    if meta is not None:
        scalars["metadata_json"] = np.asarray(meta)
    if fmt == "npz":
        np.savez(buffer, **channels, **scalars)
    elif fmt == "hdf5":
        with h5py.File(buffer, "w") as handle:
            for name, values in channels.items():
                handle.create_dataset(name, data=values)
            for key, value in scalars.items():
                handle.attrs[key] = str(value) if value.dtype.kind == "U" else value
    elif fmt == "mat":
        real = {k: (v.real if np.iscomplexobj(v) else v) for k, v in channels.items()}
        real = {k: (v.astype(np.uint8) if v.dtype == np.bool_ else v) for k, v in real.items()}
        scipy.io.savemat(buffer, {**real, **{k: v for k, v in scalars.items()}})
    elif fmt == "wav":
        data = next((v for v in channels.values() if v.size), np.zeros(4))
        data = np.asarray(data.real if np.iscomplexobj(data) else data)
        if data.dtype in (np.bool_, np.float16):
            data = data.astype(np.uint8)
        if data.dtype not in (np.float32, np.float64, np.int16, np.int32, np.uint8, np.int64):
            data = data.astype(np.float32)
        if data.dtype == np.int64:
            data = data.astype(np.int32)
        scipy.io.wavfile.write(buffer, int(min(rate, 2**22)), data.reshape(data.shape[0], -1))
        if meta is not None:
            text = json.dumps({"ppr": props.get("ppr"), "metadata": meta}, default=str).encode()
            text += b"\x00" * (1 + (len(text) + 1) % 2)
            sub = b"ICMT" + struct.pack("<I", len(text)) + text
            chunk = b"LIST" + struct.pack("<I", 4 + len(sub)) + b"INFO" + sub
            return buffer.getvalue() + chunk
    else:
        from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

        root = {k: float(v) for k, v in props.items()}
        objects = [RootObject(properties=root), GroupObject("g")]
        for name, values in channels.items():
            flat = np.ravel(values)
            if flat.dtype == np.bool_ or np.iscomplexobj(flat):
                flat = flat.real.astype(np.float64)
            extra = {"wf_increment": 1.0 / rate} if name in ("A", "B", "Z") else {}
            objects.append(ChannelObject("g", name, flat, properties=extra))
        with TdmsWriter(buffer) as writer:
            writer.write_segment(objects)
    return buffer.getvalue()


class Blob:
    """Generated file contents with a short repr (Hypothesis reports every failing example)."""

    def __init__(self, data: bytes) -> None:
        self.data = data

    def __repr__(self) -> str:
        return f"Blob({self.data[:60]!r}... {len(self.data)} bytes)"


def check(blob: Blob) -> None:
    """The property: a Recording or a one-line ValueError; through the CLI exit 0 or 2."""
    data = blob.data
    STATS["files"] += 1
    path = FOLDER / f"f{STATS['files'] % 50}.rec"
    path.write_bytes(data)
    start = time.perf_counter()
    try:
        recording = read_recording(path)
    except ValueError as error:
        elapsed = time.perf_counter() - start
        text = str(error)
        assert "\n" not in text and text.startswith(str(path)), text
        STATS["refused"] += 1
        if elapsed > STATS["slowest_refusal_s"]:
            STATS.update(slowest_refusal_s=elapsed, slowest_refusal=text[:300])
    else:
        STATS["recordings"] += 1
        assert isinstance(recording, Recording)
    STATS["slowest_read_s"] = max(STATS["slowest_read_s"], time.perf_counter() - start)
    err, out = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = main(["ias", str(path), "--out", str(FOLDER / "ias.npz"), "-q"])
    elapsed = time.perf_counter() - start
    STATS["slowest_ias_command_s"] = max(STATS["slowest_ias_command_s"], elapsed)
    message = err.getvalue()
    assert code in (0, 2), message
    assert "Traceback" not in message and "internal error" not in message, message
    if code == 2:
        assert message.count("\n") == 1 and message.startswith("planetias: error: "), message


EXAMPLES = int(os.environ.get("PLANETIAS_FUZZ_EXAMPLES", "0"))
QUICK = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
MANY = settings(QUICK, max_examples=EXAMPLES or 120, derandomize=not EXAMPLES)
STRATEGIES = {
    "raw_bytes": raw_bytes,
    "csv_text": csv_text,
    "damaged": damaged,
    "structured": structured,
}


@pytest.mark.parametrize("strategy", list(STRATEGIES))
def test_every_generated_file_is_a_recording_or_one_line(strategy):
    QUICK(given(STRATEGIES[strategy]().map(Blob))(check))()


@pytest.mark.slow
@pytest.mark.parametrize("strategy", list(STRATEGIES))
def test_many_generated_files(strategy):
    MANY(given(STRATEGIES[strategy]().map(Blob))(check))()
    report = os.environ.get("PLANETIAS_FUZZ_REPORT")
    if report:
        Path(report).write_text(json.dumps(STATS, indent=2) + "\n")


def test_absurd_recordings_are_refused_in_one_line(tmp_path):
    path = tmp_path / "late.npz"
    np.savez(path, pulse_times_s=np.array([0.0, 1.0, 1e300]))
    with pytest.raises(ValueError, match=r"pulse_times_s\[2\]: 1e\+300 is later than 1e\+10 s"):
        read_recording(path)
    path = tmp_path / "huge.h5"
    with h5py.File(path, "w") as handle:  # a petabyte promised in a few kilobytes
        handle.create_dataset("pulse_times_s", shape=(2**47,), dtype="f8", chunks=(1024,))
    with pytest.raises(ValueError, match=r"holds 140737488355328 values, more than the"):
        read_recording(path)
    path = tmp_path / "lines.npz"
    np.savez(path, pulse_times_s=np.array([0.1, 0.2]), ppr=np.int64(10**15))
    with pytest.raises(ValueError, match=r"ppr=1000000000000000 is more lines than any encoder"):
        read_recording(path)
    square = np.tile(np.r_[np.zeros(5), np.ones(5)], 4)
    form = SampledForm(np.stack([square, np.roll(square, 2), square]), 1e-300, 0.0, "ttl")
    path.write_bytes(recording_bytes(Recording([0.1, 0.2], ppr=4), "npz", form))
    with pytest.raises(ValueError, match=r"is later than 1e\+10 s: not a timestamp"):
        read_recording(path)  # edges 10 samples apart at 1e-300 Hz
