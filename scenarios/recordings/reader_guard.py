"""Reading a file with a C library that may hang or crash on damage, in a forked child.

Generated damaged files found two failures no ``try`` can catch: scipy 1.17.1's MAT v5 reader
crashed the interpreter (a segmentation fault) on an unknown data type tag, and the HDF5
library (2.0.0, through h5py 3.16) looped forever reading a variable-length string attribute
whose global heap object was zeroed. :func:`guarded` runs a reader in a forked child process
that sends its result (or its one-line ValueError) back through a pipe; when the child dies or
overruns its time, the caller gets a one-line ValueError instead of a crash or a hang. Fork is
cheap (the child shares the parent's imports: a few milliseconds); where there is no fork
(Windows) the reader runs in the process itself.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import struct
import time
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["expect_values", "guarded", "read_timeout"]

#: Seconds a guarded read may take before it is refused, plus one per this many bytes.
_BASE_TIMEOUT_S = 2.0
_BYTES_PER_S = 20e6

#: Bytes assumed per value a reader says it will load (float64).
_BYTES_PER_VALUE = 8

#: In a guarded child: the pipe to the parent (None elsewhere).
_REPORT_FD: int | None = None

_FRAME = struct.Struct("<Q")


def read_timeout(size: int) -> float:
    """Seconds allowed to read a file of ``size`` bytes [s]: 2 s plus 1 s per 20 MB."""
    return _BASE_TIMEOUT_S + size / _BYTES_PER_S


def expect_values(count: int) -> None:
    """Say, from inside a guarded read, that ``count`` values are about to be loaded.

    The parent then allows the time of that many bytes of data (8 per value) instead of the
    file's size: a compressed file of 233 kB may hold 3e7 samples (240 MB), which take longer
    than its size allows. The readers bound ``count`` first (``MOST_VALUES``). Outside a
    guarded child it does nothing.
    """
    if _REPORT_FD is not None and count > 0:
        _send(_REPORT_FD, ("expect", int(count) * _BYTES_PER_VALUE))


def _send(descriptor: int, message: tuple) -> None:
    payload = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    view = memoryview(_FRAME.pack(len(payload)) + payload)
    while view:
        view = view[os.write(descriptor, view) :]


def guarded(
    function: Callable[..., Any], *args: Any, source: str, what: str, timeout: float
) -> Any:
    """``function(*args)`` in a forked child; its result, or its ValueError re-raised.

    Parameters
    ----------
    function : callable
        The reader; returns a picklable value or raises ``ValueError`` (one line). It may
        call :func:`expect_values` before it loads large arrays.
    source : str
        The file, for messages.
    what : str
        What reads it ("the HDF5 library"), for messages.
    timeout : float
        Seconds before the child is killed [s]: of the file's size
        (:func:`read_timeout`), or of the data the child says it loads, whichever is more.

    Raises
    ------
    ValueError
        The reader's own, or one line saying that ``what`` crashed (the signal) or did not
        finish within ``timeout`` on the file.
    """
    global _REPORT_FD
    if not hasattr(os, "fork"):
        return function(*args)
    try:
        read_end, write_end = os.pipe()
    except OSError:  # out of file descriptors: read in the process itself
        return function(*args)
    try:
        with warnings.catch_warnings():  # Python 3.12 warns on fork with threads (BLAS pools)
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
    except OSError:  # no memory or process slot for a child: read in the process itself
        os.close(read_end)
        os.close(write_end)
        return function(*args)
    if pid == 0:  # the child: read, answer, leave without running the parent's cleanups
        try:
            os.close(read_end)
            _REPORT_FD = write_end
            try:
                answer: tuple = ("ok", function(*args))
            except ValueError as error:
                answer = ("error", str(error))
            except BaseException as error:  # anything else: reported as one line
                text = " ".join(str(error).split())[:200]
                answer = ("error", f"{source}: {what} failed ({type(error).__name__}: {text})")
            _send(write_end, answer)
        finally:
            os._exit(0)
    os.close(write_end)
    return _answer(read_end, pid, source, what, timeout)


def _answer(read_end: int, pid: int, source: str, what: str, timeout: float) -> Any:
    """The child's last message, waiting while it keeps its time (frames of 8-byte length
    and a pickle: ``("expect", bytes)`` extends it, ``("ok", value)`` or ``("error", text)``
    ends it)."""
    buffer = b""
    start = time.monotonic()
    allowed = timeout
    answer = None
    try:
        while answer is None:
            remaining = start + allowed - time.monotonic()
            if remaining <= 0:
                os.kill(pid, signal.SIGKILL)
                raise ValueError(
                    f"{source}: {what} did not finish reading it in {allowed:.3g} s (a damaged "
                    "file can make it loop)"
                )
            ready, _, _ = select.select([read_end], [], [], remaining)
            if not ready:
                continue
            chunk = os.read(read_end, 1 << 20)
            if not chunk:
                break
            buffer += chunk
            while len(buffer) >= _FRAME.size:
                (size,) = _FRAME.unpack_from(buffer)
                if len(buffer) < _FRAME.size + size:
                    break
                message = pickle.loads(buffer[_FRAME.size : _FRAME.size + size])
                buffer = buffer[_FRAME.size + size :]
                if message[0] == "expect":
                    allowed = max(allowed, read_timeout(message[1]))
                else:
                    answer = message
    finally:
        os.close(read_end)
        _, status = os.waitpid(pid, 0)
    if answer is None:
        how = f"signal {os.WTERMSIG(status)}" if os.WIFSIGNALED(status) else f"status {status}"
        raise ValueError(f"{source}: {what} crashed reading it ({how}): a damaged file")
    kind, value = answer
    if kind == "error":
        raise ValueError(value)
    return value
