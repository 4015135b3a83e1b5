"""Stacks of small systems solved in threads (model/stacked_solve.py): the same numbers as
numpy's one call, bit for bit; blocks of work covering their range once, in threads or in
turn; the thread setting validated."""

from __future__ import annotations

import numpy as np
import pytest

from planetias.model.stacked_solve import (
    BLOCK,
    MIN_PER_THREAD,
    REFERENCE_ORDER,
    block_of,
    over_blocks,
    per_thread,
    solve_stack,
    thread_count,
)


def _stack(count, n=12, m=5, seed=0):
    rng = np.random.default_rng(seed)
    a = np.eye(n) + 0.3 * rng.standard_normal((count, n, n))
    return a, rng.standard_normal((count, n, m))


@pytest.mark.parametrize("threads", ["1", "2", "3"])
def test_a_split_stack_is_numpys_solve_bit_for_bit(monkeypatch, threads):
    monkeypatch.setenv("PLANETIAS_THREADS", threads)
    a, b = _stack(3 * MIN_PER_THREAD + 17)
    x = solve_stack(a, b)
    assert np.array_equal(x, np.linalg.solve(a, b))
    # and it solves the systems (not only agrees with numpy)
    assert np.max(np.abs(a @ x - b)) < 1e-10


def test_other_shapes_take_one_call():
    a, b = _stack(1, n=4, m=1)
    assert np.array_equal(solve_stack(a[0], b[0]), np.linalg.solve(a[0], b[0]))


def test_a_singular_system_raises_from_its_thread(monkeypatch):
    monkeypatch.setenv("PLANETIAS_THREADS", "2")
    a, b = _stack(2 * MIN_PER_THREAD)
    a[-1] = 0.0
    with pytest.raises(np.linalg.LinAlgError):
        solve_stack(a, b)


@pytest.mark.parametrize("bad", ["0", "-2", "two", "1.5", " 2x"])
def test_the_thread_setting_is_validated(monkeypatch, bad):
    monkeypatch.setenv("PLANETIAS_THREADS", bad)
    with pytest.raises(ValueError, match="PLANETIAS_THREADS"):
        thread_count()


@pytest.mark.parametrize("threads", ["1", "2"])
@pytest.mark.parametrize("count, block", [(0, 7), (5, 7), (2 * MIN_PER_THREAD + 3, 100)])
def test_the_blocks_cover_their_range_once(monkeypatch, threads, count, block):
    monkeypatch.setenv("PLANETIAS_THREADS", threads)
    seen = np.zeros(count, dtype=int)
    calls = []

    def work(start, stop):
        calls.append((start, stop))
        seen[start:stop] += 1

    over_blocks(work, count, block)
    assert np.all(seen == 1)
    assert all(0 < stop - start <= block for start, stop in calls)
    assert len(calls) == -(-count // block)


def test_a_block_s_error_is_raised(monkeypatch):
    monkeypatch.setenv("PLANETIAS_THREADS", "2")

    def work(start, stop):
        if start <= 1500 < stop:
            raise np.linalg.LinAlgError(f"singular in {start}..{stop}")

    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        over_blocks(work, 2 * MIN_PER_THREAD, 256)


@pytest.mark.parametrize("count, block", [(-1, 4), (2.5, 4), (True, 4), (10, 0), (10, 1.5)])
def test_the_block_arguments_are_validated(count, block):
    with pytest.raises(ValueError, match=r"count=|block="):
        over_blocks(lambda start, stop: None, count, block)


def test_larger_systems_split_and_block_sooner():
    """The split's and the block's sizes were measured at 30 x 30; a system of 80 is about
    19 times the work and 7 times the bytes, so 53 of them a thread pay and 144 fill a block
    (the realistic set's 1,250 stage systems a sun period ran on one core at 1,000)."""
    assert (per_thread(REFERENCE_ORDER), block_of(REFERENCE_ORDER)) == (MIN_PER_THREAD, BLOCK)
    assert (per_thread(80), block_of(80)) == (53, 144)
    assert per_thread(10**6) == 1 and block_of(10**6) == 1
    assert per_thread(2) > MIN_PER_THREAD and block_of(2) > BLOCK


@pytest.mark.parametrize(("order", "threads_used"), [(30, 1), (80, 2)])
def test_the_systems_order_decides_the_threads(monkeypatch, order, threads_used):
    import threading
    import time

    monkeypatch.setenv("PLANETIAS_THREADS", "2")
    seen, sizes = set(), []

    def work(start, stop):  # long enough that a second thread, if any, takes a share
        seen.add(threading.get_ident())
        sizes.append(stop - start)
        time.sleep(0.02)

    over_blocks(work, 1250, order=order)
    assert len(seen) == threads_used
    assert max(sizes) == min(block_of(order), 1250) and sum(sizes) == 1250
    with pytest.raises(ValueError, match=r"order=0 must be"):
        over_blocks(work, 10, order=0)
