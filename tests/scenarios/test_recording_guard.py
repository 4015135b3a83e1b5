"""Readers whose libraries crash or loop on damaged files run in a forked child."""

from __future__ import annotations

import faulthandler
import os
import signal
import time

import numpy as np
import pytest

from planetias.scenarios.recordings.reader_guard import guarded
from planetias.scenarios.recordings.recording import Recording
from planetias.scenarios.recordings.recording_io import read_recording
from planetias.scenarios.recordings.write_formats import recording_bytes

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork: read in-process")


def test_the_result_and_the_readers_own_error_come_back():
    assert guarded(lambda x: {"a": np.arange(3) * x}, 2, source="f", what="w", timeout=5)[
        "a"
    ].tolist() == [0, 2, 4]

    def refuse():
        raise ValueError("f: line 3: bad")

    with pytest.raises(ValueError, match=r"^f: line 3: bad$"):
        guarded(refuse, source="f", what="w", timeout=5)


def test_a_crash_and_a_hang_are_one_line():
    def crash():
        faulthandler.disable()  # pytest's handler would print the child's stack
        os.kill(os.getpid(), signal.SIGSEGV)

    with pytest.raises(ValueError, match=r"f: the library crashed reading it \(signal 11\)"):
        guarded(crash, source="f", what="the library", timeout=5)
    start = time.monotonic()
    with pytest.raises(ValueError, match=r"f: the library did not finish reading it in 0.3 s"):
        guarded(lambda: time.sleep(30), source="f", what="the library", timeout=0.3)
    assert time.monotonic() - start < 10  # killed, not waited for


def test_an_hdf5_file_whose_global_heap_is_zeroed_is_refused(tmp_path):
    # found by the fuzz tests: with the tail of the metadata string and the heap's next
    # header zeroed, HDF5 2.0 (h5py 3.16) loops forever reading the attribute
    meta = {"first_pulse_line": 40}
    edges = 1e-3 + np.arange(60) * 1e-3 * (1 + 0.01 * np.sin(np.arange(60) / 5))
    data = bytearray(recording_bytes(Recording(edges, ppr=50, metadata=meta), "hdf5"))
    at = data.find(b'{"first_pulse_line": 40}')
    assert at > 0
    data[at + 11 : at + 34] = bytes(23)
    path = tmp_path / "r.h5"
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError) as error:
        read_recording(path)
    assert str(error.value).startswith(str(path)) and "\n" not in str(error.value)
