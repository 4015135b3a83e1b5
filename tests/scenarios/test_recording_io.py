"""Encoder recordings: CSV, NPZ and HDF5 by content, one-line errors, simulated artefacts."""

from __future__ import annotations

import io
import json

import h5py
import numpy as np
import pytest

from planetias.diagnostics import estimate_line_spacing_error, ias_from_pulse_times
from planetias.scenarios.recordings.recording_io import (
    Recording,
    read_recording,
    recording_bytes,
    simulated_recording,
    write_recording,
)

PPR = 100
SPEED = 20.0  # [rad/s]
STEP = 2 * np.pi / PPR


def train(n: int = 5 * PPR + 1, ripple: float = 0.0) -> np.ndarray:
    """Edge times [s] of a carrier at SPEED with a 12th-order speed ripple (relative)."""
    k = np.arange(n)
    angle = k * STEP
    # t(angle) for speed(angle) = SPEED (1 + ripple cos(12 angle)), to first order
    return 1e-3 + angle / SPEED - ripple * np.sin(12 * angle) / (12 * SPEED)


def seconds() -> Recording:
    return Recording(train(), ppr=PPR, source="test", metadata={"run": 7, "note": "a b"})


def ticks() -> Recording:
    clock = 1e8
    counts = np.floor(train() * clock).astype(np.int64)
    return Recording(counts / clock, ppr=PPR, clock_frequency=clock, ticks=counts)


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".h5", ".hdf5"])
@pytest.mark.parametrize("make", [seconds, ticks])
def test_round_trip(tmp_path, suffix, make):
    original = make()
    path = write_recording(tmp_path / f"r{suffix}", original)
    back = read_recording(path)
    assert back.ppr == PPR and back.n_pulses == original.n_pulses
    assert back.metadata == original.metadata
    assert back.source == str(path)
    if original.ticks is None:
        assert back.ticks is None and back.clock_frequency is None
        np.testing.assert_allclose(back.pulse_times, original.pulse_times, rtol=0, atol=1e-15)
    else:
        assert back.clock_frequency == 1e8
        np.testing.assert_array_equal(back.ticks, original.ticks)


@pytest.mark.parametrize(("written", "named"), [("npz", "a.csv"), ("csv", "b.h5"), ("hdf5", "c")])
def test_format_comes_from_the_content_not_the_suffix(tmp_path, written, named):
    path = tmp_path / named
    path.write_bytes(recording_bytes(seconds(), written))
    assert read_recording(path).n_pulses == seconds().n_pulses


def test_csv_dialects(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text(
        "# clock_hz=1e6\r\n# ppr=4\r\n# rig=bench 2\r\n\r\n10\r\n# mid-file\r\n20\r\n31\r\n"
    )
    r = read_recording(path)  # no header: ticks, because a clock is given
    np.testing.assert_array_equal(r.ticks, [10, 20, 31])
    assert (r.ppr, r.clock_frequency, r.metadata) == (4, 1e6, {"rig": "bench 2"})
    path.write_text("time_s\n0.5\n0.75\n1.0")  # header, no final newline, not cut
    assert read_recording(path, ppr=8).ppr == 8
    path.write_text("0.5\n0.75\n")  # neither header nor comments: seconds
    np.testing.assert_array_equal(read_recording(path).pulse_times, [0.5, 0.75])


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("", "r.csv: is empty"),
        ("time_s\n0.1\n0.2\nabc\n0.4\n", "line 4: 'abc' is not a number [s]"),
        ("0.1\n0.2\n0,3\n", "line 3: '0,3' is not a number [s] (one timestamp a line"),
        ("time_s\n0.1\nnan\n0.3\n", "line 3: 'nan' is not a finite timestamp"),
        ("-0.1\n0.3\n", "line 1: '-0.1' is negative"),
        (
            "0.1\n0.3\n0.2\n",
            "line 3: '0.2' is not greater than the pulse before it (line 2: '0.3')",
        ),
        ("0.1\n0.3\n0.3\n", "line 3: '0.3' is not greater than the pulse before it"),
        ("time_s\n0.100000\n0.200000\n0.300000\n0.40", "line 5: '0.40' looks cut off"),
        ("ticks\n# clock_hz=1e6\n100000\n200000\n30", "line 5: '30' looks cut off"),
        ("0.1\n0.2\n0.3e", "line 3: '0.3e' is not a number [s] (the last line: truncated file?)"),
        (
            "0.3\n0.2",
            "is not greater than the pulse before it (line 1: '0.3'): timestamps must "
            "increase (the file ends without a newline: truncated?)",
        ),
        (
            "seconds since start\n0.1\n",
            "line 1: 'seconds since start' is neither a number nor a header naming the unit",
        ),
        ("index,time_s\n0,0.1\n", "holds 1 pulse; at least 2 are needed"),
        ("index,A\n0,0.1\n1,0.2\n", "line 1: columns index, A: none is named for edge times"),
        (
            "time_s,A\n0,0.1\n1e-3,0.2\n2e-3,0.3\n4e-3,0.4\n",
            "line 5: column 'time_s' is not sampled at a constant rate (0.002 s",
        ),
        ("A,B\n0.1,0.2\n0.3\n", "line 3: not 2 numbers (A, B)"),
        ("ticks\n10\n20\n", "holds counter ticks but no clock_hz"),
        (
            "# clock_hz=1e6\n10\n20.5\n",
            "line 3: '20.5' is not an integer tick count (the file says",
        ),
        ("# clock_hz=fast\n10\n", "line 1: clock_hz='fast' is not a number [Hz]"),
        ("# clock_hz=-5\n10\n", "line 1: clock_hz='-5' must be a positive number [Hz]"),
        ("# ppr=2500.5\n0.1\n0.2\n", "line 1: ppr='2500.5' must be a positive whole number"),
        ("# metadata=[1]\n0.1\n0.2\n", "line 1: metadata must be a JSON object"),
        ("time_s\n", "holds no pulses"),
        ("0.5\n", "holds 1 pulse; at least 2 are needed"),
    ],
)
def test_bad_text_is_one_line_naming_the_place(tmp_path, content, message):
    path = tmp_path / "r.csv"
    path.write_text(content)
    with pytest.raises(ValueError) as error:
        read_recording(path)
    text = str(error.value)
    assert message in text and "\n" not in text
    assert text.startswith(str(path))


def _npz(**arrays) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def _h5(build) -> bytes:
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as handle:
        build(handle)
    return buffer.getvalue()


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (recording_bytes(seconds(), "npz")[:200], "truncated or corrupt NPZ (zip) archive"),
        (recording_bytes(seconds(), "hdf5")[:600], "truncated or corrupt HDF5 file"),
        (
            _npz(times=np.arange(3.0)),
            "an NPZ archive without 'pulse_times_s' or 'ticks' (it holds times)",
        ),
        (
            _npz(pulse_times_s=np.ones(2), ticks=np.ones(2, int)),
            "holds both pulse_times_s and ticks",
        ),
        (_npz(pulse_times_s=[0.1, np.nan, 0.3]), "pulse_times_s[1]: nan is not a finite timestamp"),
        (
            _npz(pulse_times_s=[0.1, 0.3, 0.2]),
            "pulse_times_s[2]: 0.2 is not greater than the pulse before it (pulse_times_s[1]: 0.3)",
        ),
        (_npz(pulse_times_s=[[0.1, 0.2], [0.3, 0.4]]), "pulse_times_s must be 1-D"),
        (_npz(pulse_times_s=np.array(["a", "b"])), "pulse_times_s must hold numbers [s]"),
        (_npz(pulse_times_s=np.array([0.1, None])), "'pulse_times_s' cannot be read"),
        (_npz(ticks=[1, 2], clock_hz=[1e6, 2e6]), "clock_hz must be a scalar"),
        (_npz(ticks=[1.0, 2.5], clock_hz=1e6), "ticks[1]: 2.5 is not an integer tick count"),
        (_npz(ticks=[1, 2]), "holds counter ticks but no clock_hz"),
        (_npz(pulse_times_s=[0.1, 0.2], ppr=0), "ppr=0 must be a positive whole number"),
        (
            _h5(lambda h: h.create_dataset("t", data=[0.1, 0.2])),
            "an HDF5 file without 'pulse_times_s' or 'ticks' (it holds t)",
        ),
        (
            _h5(
                lambda h: h.create_dataset("ticks", data=[5, 3]).attrs.__setitem__("clock_hz", 1e6)
            ),
            "ticks[1]: 3.0 is not greater than the pulse before it",
        ),
        (b"\x00\x01\x02\xff\xfe", "not a recording: neither CSV text"),
        (b"\x93NUMPY\x01\x00", "is a single .npy array, not a recording"),
    ],
)
def test_bad_binary_is_one_line(tmp_path, data, message):
    path = tmp_path / "r.bin"
    path.write_bytes(data)
    with pytest.raises(ValueError) as error:
        read_recording(path)
    assert message in str(error.value) and "\n" not in str(error.value)


def test_hdf5_attributes_on_the_root_count(tmp_path):
    def build(handle):
        handle.create_dataset("ticks", data=np.array([10, 20, 30]))
        handle.attrs["clock_hz"] = 1e3
        handle.attrs["ppr"] = 3

    path = tmp_path / "r.h5"
    path.write_bytes(_h5(build))
    r = read_recording(path)
    assert (r.ppr, r.clock_frequency) == (3, 1e3)
    np.testing.assert_allclose(r.pulse_times, [0.01, 0.02, 0.03])


def test_ppr_of_the_file_and_of_the_caller_must_agree(tmp_path):
    path = write_recording(tmp_path / "r.npz", seconds())
    assert read_recording(path, ppr=PPR).ppr == PPR
    with pytest.raises(ValueError, match=r"the file says ppr=100 but ppr=99 was given"):
        read_recording(path, ppr=99)
    with pytest.raises(ValueError, match=r"--ppr: ppr=0 must be a positive whole number"):
        read_recording(path, ppr=0)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_recording(tmp_path / "nope.csv")
    with pytest.raises(ValueError, match="is a directory, not a file"):
        read_recording(tmp_path)


def test_write_needs_a_known_suffix_and_leaves_nothing_otherwise(tmp_path):
    with pytest.raises(ValueError, match=r"unknown recording suffix '\.txt'; use one of \.csv"):
        write_recording(tmp_path / "r.txt", seconds())
    assert list(tmp_path.iterdir()) == []


def test_recording_validates_itself():
    with pytest.raises(ValueError, match=r"pulse_times\[1\]: 0.1 is not greater"):
        Recording(np.array([0.2, 0.1]))
    with pytest.raises(ValueError, match="ticks and clock_frequency come together"):
        Recording(np.array([0.1, 0.2]), clock_frequency=1e6)
    with pytest.raises(ValueError, match="ppr=0 must be a positive integer"):
        Recording(np.array([0.1, 0.2]), ppr=0)


def test_csv_keeps_metadata_as_json(tmp_path):
    path = write_recording(tmp_path / "r.csv", seconds())
    lines = path.read_text().splitlines()
    meta = next(line for line in lines if line.startswith("# metadata="))
    assert json.loads(meta.removeprefix("# metadata=")) == {"run": 7, "note": "a b"}
    assert "time_s" in lines


# -- simulated recordings ------------------------------------------------------------------------
def test_ideal_recording_is_the_input():
    t = train(ripple=1e-3)
    r = simulated_recording(t, PPR)
    np.testing.assert_array_equal(r.pulse_times, t)
    assert r.ticks is None and r.ppr == PPR


def test_ias_noise_has_the_requested_rms():
    t = train(n=40 * PPR + 1, ripple=1e-3)
    ideal = ias_from_pulse_times(t, PPR).speed
    noisy = ias_from_pulse_times(
        simulated_recording(t, PPR, ias_noise_rad_per_s=0.05).pulse_times, PPR
    ).speed
    assert np.std(noisy - ideal) == pytest.approx(0.05, rel=0.05)


def test_line_error_is_periodic_with_the_requested_rms():
    t = train(n=30 * PPR + 1)
    r = simulated_recording(t, PPR, line_error_rms_rad=2e-4, seed=3)
    shift = (r.pulse_times - t) * SPEED  # [rad]: the line's angular offset at constant speed
    np.testing.assert_allclose(shift[PPR : 2 * PPR], shift[:PPR], rtol=1e-9, atol=1e-15)
    assert np.std(shift[:PPR]) == pytest.approx(2e-4, rel=0.25)  # 100 draws
    assert abs(np.mean(shift[:PPR])) < 1e-12  # zero mean: no rotation of the disc
    # the line-spacing estimator finds the same error back
    estimate = estimate_line_spacing_error(r.pulse_times, PPR)
    np.testing.assert_allclose(
        estimate.angle_error - estimate.angle_error.mean(),
        shift[:PPR] - shift[:PPR].mean(),
        atol=2e-6,
    )


def test_jitter_and_quantization():
    t = train()
    jittered = simulated_recording(t, PPR, timing_jitter_s=1e-7, seed=1)
    assert np.std(jittered.pulse_times - t) == pytest.approx(1e-7, rel=0.15)
    counted = simulated_recording(t, PPR, counter_clock_Hz=1e6)
    np.testing.assert_array_equal(counted.ticks, np.floor(t * 1e6).astype(np.int64))
    assert counted.clock_frequency == 1e6
    np.testing.assert_array_equal(counted.pulse_times, counted.ticks / 1e6)


def test_artefacts_are_seeded_and_independent():
    t = train()
    kwargs = {"line_error_rms_rad": 1e-4, "timing_jitter_s": 1e-8, "ias_noise_rad_per_s": 1e-3}
    a = simulated_recording(t, PPR, seed=5, **kwargs).pulse_times
    b = simulated_recording(t, PPR, seed=5, **kwargs).pulse_times
    c = simulated_recording(t, PPR, seed=6, **kwargs).pulse_times
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # the line offsets do not depend on the record length
    short = simulated_recording(t[: 2 * PPR], PPR, seed=5, line_error_rms_rad=1e-4).pulse_times
    long = simulated_recording(t, PPR, seed=5, line_error_rms_rad=1e-4).pulse_times
    np.testing.assert_allclose(
        short[5 : PPR + 5] - t[5 : PPR + 5], long[5 : PPR + 5] - t[5 : PPR + 5], rtol=1e-12, atol=0
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"timing_jitter_s": 1e-2}, "timing_jitter_s=0.01 is too large: edges"),
        ({"ias_noise_rad_per_s": 1e3}, "ias_noise_rad_per_s=1000.0 turns the speed of interval"),
        ({"counter_clock_Hz": 10.0}, "counter_clock_Hz=10.0 is too slow: pulses"),
        ({"line_error_rms_rad": -1.0}, "line_error_rms_rad=-1.0 must be a finite number >= 0"),
    ],
)
def test_impossible_artefacts_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(".", r"\.")):
        simulated_recording(train(), PPR, seed=0, **kwargs)
