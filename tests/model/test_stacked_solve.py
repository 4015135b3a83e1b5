"""Stacks of small systems solved in threads (model/stacked_solve.py): the same numbers as
numpy's one call, bit for bit, and the thread setting validated."""

from __future__ import annotations

import numpy as np
import pytest

from planetias.model.stacked_solve import MIN_PER_THREAD, solve_stack, thread_count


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
