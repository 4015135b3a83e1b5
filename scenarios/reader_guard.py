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
import time
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["guarded", "read_timeout"]

#: Seconds a guarded read may take before it is refused, plus one per this many bytes.
_BASE_TIMEOUT_S = 2.0
_BYTES_PER_S = 20e6


def read_timeout(size: int) -> float:
    """Seconds allowed to read a file of ``size`` bytes [s]: 2 s plus 1 s per 20 MB."""
    return _BASE_TIMEOUT_S + size / _BYTES_PER_S


def guarded(
    function: Callable[..., Any], *args: Any, source: str, what: str, timeout: float
) -> Any:
    """``function(*args)`` in a forked child; its result, or its ValueError re-raised.

    Parameters
    ----------
    function : callable
        The reader; returns a picklable value or raises ``ValueError`` (one line).
    source : str
        The file, for messages.
    what : str
        What reads it ("the HDF5 library"), for messages.
    timeout : float
        Seconds before the child is killed [s].

    Raises
    ------
    ValueError
        The reader's own, or one line saying that ``what`` crashed (the signal) or did not
        finish within ``timeout`` on the file.
    """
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
            try:
                answer: tuple = ("ok", function(*args))
            except ValueError as error:
                answer = ("error", str(error))
            except BaseException as error:  # anything else: reported as one line
                text = " ".join(str(error).split())[:200]
                answer = ("error", f"{source}: {what} failed ({type(error).__name__}: {text})")
            payload = pickle.dumps(answer, protocol=pickle.HIGHEST_PROTOCOL)
            view = memoryview(payload)
            while view:
                view = view[os.write(write_end, view) :]
        finally:
            os._exit(0)
    os.close(write_end)
    chunks = []
    deadline = time.monotonic() + timeout
    try:
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                os.kill(pid, signal.SIGKILL)
                raise ValueError(
                    f"{source}: {what} did not finish reading it in {timeout:.3g} s (a damaged "
                    "file can make it loop)"
                )
            ready, _, _ = select.select([read_end], [], [], remaining)
            if ready:
                chunk = os.read(read_end, 1 << 20)
                if not chunk:
                    break
                chunks.append(chunk)
    finally:
        os.close(read_end)
        _, status = os.waitpid(pid, 0)
    if not chunks:
        how = f"signal {os.WTERMSIG(status)}" if os.WIFSIGNALED(status) else f"status {status}"
        raise ValueError(f"{source}: {what} crashed reading it ({how}): a damaged file")
    kind, value = pickle.loads(b"".join(chunks))
    if kind == "error":
        raise ValueError(value)
    return value
