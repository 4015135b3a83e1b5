"""The node memo: the numeric mesh stiffness's parameter-free parts kept per grid.

Tiers (DESIGN.md section 8): invariants. The memo's own rules (a grid is recognised by its
content, a different key or node misses, arrays come back read-only, the byte limit holds,
a copy starts empty), and the memoised mesh stiffness against the casadi model (another
path) after interleaved evaluations at several grids, teeth and losses: a memo keyed on too
little (a tooth or a grid it ignores) returns an earlier evaluation's values and fails here.
"""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

from planetias.model.dynamics import PlanetaryModel
from planetias.model.faults import FAULT_LOCATIONS
from planetias.model.node_memo import NodeMemo
from planetias.scenarios.loader import load_scenario


def test_a_grid_is_recognised_by_its_content_and_a_changed_node_or_key_misses():
    memo = NodeMemo()
    calls = []

    def compute(tag):
        def run():
            calls.append(tag)
            return np.arange(4.0) + len(calls)

        return run

    grid = np.linspace(0.0, 1.0, 101)
    first = memo.get(grid, "series", compute("a"))
    again = memo.get(grid.copy(), "series", compute("b"))  # another array, the same nodes
    assert again is first and calls == ["a"]
    moved = grid.copy()
    moved[50] += 1e-15
    memo.get(moved, "series", compute("c"))
    memo.get(grid, ("pulse", 3.0), compute("d"))
    memo.get(grid, ("pulse", 4.0), compute("e"))
    assert calls == ["a", "c", "d", "e"]
    assert (memo.hits, memo.misses) == (1, 4)


def test_kept_arrays_are_read_only():
    memo = NodeMemo()
    value, slope = memo.get(np.zeros(3), "pair", lambda: (np.ones(3), np.ones(3)))
    with pytest.raises(ValueError, match="read-only"):
        value[0] = 2.0
    with pytest.raises(ValueError, match="read-only"):
        slope += 1.0


def test_the_byte_limit_drops_the_least_recently_used_first():
    memo = NodeMemo(limit_bytes=3 * 800)  # three arrays of 100 floats
    grid = np.zeros(100)
    for key in "abc":
        memo.get(grid, key, lambda: np.ones(100))
    memo.get(grid, "a", lambda: pytest.fail("'a' was kept"))  # 'a' now the most recent
    memo.get(grid, "d", lambda: np.ones(100))  # drops 'b'
    assert memo.nbytes == 3 * 800
    recomputed = []
    memo.get(grid, "b", lambda: recomputed.append("b") or np.ones(100))
    memo.get(grid, "a", lambda: recomputed.append("a") or np.ones(100))
    assert recomputed == ["b"]
    huge = memo.get(grid, "huge", lambda: np.ones(1000))  # larger than the limit: not kept
    assert huge.size == 1000 and memo.nbytes <= 3 * 800
    with pytest.raises(ValueError, match=r"limit_bytes=-1 must be"):
        NodeMemo(limit_bytes=-1)


def test_a_copy_or_a_pickle_starts_empty():
    memo = NodeMemo(limit_bytes=1000)
    memo.get(np.zeros(2), "k", lambda: np.ones(2))
    for other in (copy.deepcopy(memo), pickle.loads(pickle.dumps(memo))):
        assert other.nbytes == 0 and other.limit_bytes == 1000
        assert other.get(np.zeros(2), "k", lambda: np.full(2, 7.0))[0] == 7.0


@pytest.fixture(scope="module")
def full():
    scenario = load_scenario("paper/healthy")
    return PlanetaryModel(scenario.parameters, fault_locations=FAULT_LOCATIONS)


def test_the_memoised_stiffness_is_the_casadi_model_s_after_interleaved_evaluations(full):
    """Two grids, three teeth of each gear and several losses, visited in an order that reuses
    each grid's entries: every evaluation equals the casadi model at its own values."""
    rng = np.random.default_rng(11)
    grids = [np.sort(rng.uniform(0.0, 2.0 * np.pi, 700)) for _ in range(2)]
    cases = [
        {"stiffness_loss": 0.3, "fault_tooth": 0.0, "eccentricity_a": 0.2},
        {"stiffness_loss": 0.5, "fault_tooth": 4.0, "eccentricity_b": -0.3},
        {"planet_fault_loss": 0.4, "planet_fault_tooth": 7.0, "planet_fault_planet": 1.0},
        {"planet_fault_loss": 0.4, "planet_fault_tooth": 12.0, "planet_fault_planet": 2.0},
        {"ring_fault_loss": 0.6, "ring_fault_tooth": 11.0},
        {"ring_fault_loss": 0.6, "ring_fault_tooth": 40.0, "stiffness_loss": 0.2},
    ]
    excitation = full.excitation
    for _ in range(2):
        for phi in grids:
            for values in cases:
                p = full.parameter_vector(**values)
                twin = excitation.model_values_of(phi.copy(), p)
                model = np.vstack(
                    [
                        np.asarray(v.full())
                        for v in full.mesh_stiffness.map(phi.size)(phi[None, :], p)
                    ]
                )
                np.testing.assert_allclose(twin.k, model, rtol=1e-9, atol=1e-9 * model.max())


def test_a_grid_key_reads_the_nodes_once_and_finds_the_same_entries():
    memo = NodeMemo()
    grid = np.linspace(0.0, 3.0, 31)
    kept = memo.get(grid, "series", lambda: np.ones(31))
    key = memo.grid(grid.copy())
    assert memo.get(key, "series", lambda: pytest.fail("recomputed")) is kept
    other = memo.grid(grid + 1.0)
    assert memo.get(other, "series", lambda: np.zeros(31))[0] == 0.0
