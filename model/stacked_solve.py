"""Stacks of small linear systems, solved on every core the process may use.

The collocation solves one small system a step (its stage velocities, 30 x 30 on the paper's
set, 80 x 80 on the translational one) for thousands to tens of thousands of steps an
evaluation, and numpy's stacked ``solve`` runs them one LAPACK call after another on one
core. Here the stack is cut into contiguous pieces solved in threads (numpy releases the GIL
in its linear algebra loops); every matrix still goes through the same LAPACK call, so the
result is bit for bit the one-thread one. Measured on this 2-core machine, idle: 38,750
systems of 30 with 21 right-hand sides 0.98 s in one thread, 0.63 s in two; 5,000 of 54 with
37, 0.34 s and 0.23 s (docs/performance.md section 3).

:func:`over_blocks` hands the same threads contiguous blocks of any such work (the
collocation builds, solves and sums its stage systems a cache-sized block at a time).

``$PLANETIAS_THREADS`` sets the threads (a positive integer; default: the cores this process
may run on). A process forked after the pool was made makes its own.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

__all__ = [
    "BLOCK",
    "MIN_PER_THREAD",
    "REFERENCE_ORDER",
    "block_of",
    "over_blocks",
    "per_thread",
    "solve_stack",
    "thread_count",
]

MIN_PER_THREAD = 1000
"""Systems a thread must get for a split to pay (below, one call) [-]."""

BLOCK = 1024
"""Systems :func:`over_blocks` hands one call: a block's 30 x 30 matrices (7 MB) are built,
solved and read while they are in the cache, where the whole stack's 280 MB go through memory
three times (measured: 1.3 s against 2.2 s for 38,750 systems, one thread) [-]."""

REFERENCE_ORDER = 30
"""The systems' order :data:`MIN_PER_THREAD` and :data:`BLOCK` were measured at (the paper's
stage systems) [-]. Larger systems scale them: the work of one solve grows with the cube of
the order, its matrix with the square (:func:`per_thread`, :func:`block_of`)."""

_pool: tuple[int, int, ThreadPoolExecutor] | None = None  # (pid, threads, pool)


def per_thread(order: int) -> int:
    """Systems of ``order`` a thread must get for a split to pay: :data:`MIN_PER_THREAD`
    systems' work at :data:`REFERENCE_ORDER` [-]. The realistic set's 80 x 80 stage systems
    split at 53 a thread, so its sun period's 1,250 steps run on two cores (at 1,000 they
    ran on one)."""
    return max(1, math.ceil(MIN_PER_THREAD * (REFERENCE_ORDER / max(int(order), 1)) ** 3))


def block_of(order: int) -> int:
    """Systems of ``order`` in one cache-sized block: :data:`BLOCK` matrices' bytes at
    :data:`REFERENCE_ORDER` [-] (144 of 80 x 80)."""
    return max(1, int(BLOCK * (REFERENCE_ORDER / max(int(order), 1)) ** 2))


def thread_count() -> int:
    """Threads for a stack: ``$PLANETIAS_THREADS``, else the cores this process may use."""
    value = os.environ.get("PLANETIAS_THREADS")
    if value is None or value == "":
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except AttributeError:  # not on Linux
            return max(1, os.cpu_count() or 1)
    try:
        count = int(value)
    except ValueError:
        count = 0
    if count < 1 or str(count) != value.strip():
        raise ValueError(f"PLANETIAS_THREADS={value!r} must be a positive integer")
    return count


def _executor(threads: int) -> ThreadPoolExecutor:
    """The process's pool, of ``threads`` workers (remade when forked or when the setting
    changes)."""
    global _pool
    pid = os.getpid()
    if _pool is None or _pool[0] != pid or _pool[1] != threads:
        if _pool is not None and _pool[0] == pid:
            _pool[2].shutdown(wait=False)
        _pool = (pid, threads, ThreadPoolExecutor(max_workers=threads))
    return _pool[2]


def over_blocks(work, count: int, block: int | None = None, order: int = REFERENCE_ORDER) -> None:
    """Call ``work(start, stop)`` on contiguous blocks of ``range(count)`` of ``block`` items
    (default :func:`block_of` ``order``), in :func:`thread_count` threads where each gets
    :func:`per_thread` ``order`` items or more, else in turn. ``order`` is that of the
    systems an item solves. ``work`` writes its block's results where the caller reads them;
    what one call raises is raised here."""
    if isinstance(count, bool) or int(count) != count or count < 0:
        raise ValueError(f"count={count!r} must be a non-negative integer")
    if isinstance(order, bool) or int(order) != order or order < 1:
        raise ValueError(f"order={order!r} must be a positive integer")
    if block is None:
        block = block_of(order)
    if isinstance(block, bool) or int(block) != block or block < 1:
        raise ValueError(f"block={block!r} must be a positive integer")
    count, block = int(count), int(block)
    starts = list(range(0, count, block))
    cores = thread_count()
    threads = max(1, min(cores, count // per_thread(order), len(starts)))

    def share(k: int) -> None:  # thread k: every threads-th block, in turn
        for start in starts[k::threads]:
            work(start, min(start + block, count))

    if threads == 1:
        share(0)
        return
    list(_executor(cores).map(share, range(threads)))  # raises what a block raised


def solve_stack(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.linalg.solve(a, b)`` for a stack ``a`` (K, n, n) and ``b`` (K, n, m), the stack
    cut among :func:`thread_count` threads where each gets :func:`per_thread` of the
    systems' order or more (any other shapes: one call)."""
    a, b = np.asarray(a), np.asarray(b)
    count = len(a) if a.ndim == 3 and b.ndim == 3 and len(b) == len(a) else 0
    threads = min(thread_count(), count // per_thread(a.shape[-1])) if count else 0
    if threads < 2:
        return np.linalg.solve(a, b)
    out = np.empty(b.shape, dtype=np.result_type(a, b, np.float64))
    edges = np.linspace(0, count, threads + 1).astype(int)

    def piece(k: int) -> None:
        part = slice(edges[k], edges[k + 1])
        out[part] = np.linalg.solve(a[part], b[part])

    list(_executor(thread_count()).map(piece, range(threads)))  # raises what a piece raised
    return out
