"""Values at a node grid that no fitted parameter moves, computed once while the grid repeats.

The identification evaluates the mesh stiffness (:meth:`.excitation.MeshExcitation.
model_values`) at the same collocation nodes on every residual and Jacobian of a fit, and
most of that evaluation does not depend on the unknowns: the healthy meshes' Fourier series
and their slopes, the modulation's ``sin x`` and ``cos x`` are functions of the carrier angle
alone, and a faulty tooth's pulse and its slope change with the tooth only, which a fit holds
fixed. Measured on the paper's four recordings (cProfile, December 2026): ``model_values``
was 11.5 s of 40 s, its Clenshaw sums 3.9 s and its B-splines 3.5 s.

:class:`NodeMemo` keeps such arrays by (grid, key). A grid is recognised by its content (a
hash of its bytes, confirmed element by element), so a caller's new array holding the same
nodes hits. The arrays are returned read-only (a caller that writes into one fails loudly
instead of corrupting later evaluations), and the least recently used go first once the
memo holds more than its byte limit. The values are those of the same expressions computed
afresh, to the bit: nothing is approximated.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from dataclasses import dataclass

import numpy as np

__all__ = ["DEFAULT_LIMIT_BYTES", "GridKey", "NodeMemo"]

DEFAULT_LIMIT_BYTES = 96 * 2**20
"""Bytes one memo may hold [B]: the six parameter-free arrays of the planet's long period on
``realistic/*`` (193,750 nodes, 3 planets: 4.6 MB each) and several teeth's pulses."""


def _readonly(value):
    """``value`` with every array in it made read-only (arrays, or tuples of arrays)."""
    if isinstance(value, tuple):
        return tuple(_readonly(v) for v in value)
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
    return value


def _nbytes(value) -> int:
    if isinstance(value, tuple):
        return sum(_nbytes(v) for v in value)
    return int(getattr(value, "nbytes", 0))


@dataclass(frozen=True)
class GridKey:
    """A grid's content as :class:`NodeMemo` knows it (valid for the memo that gave it)."""

    ident: tuple[int, int]


class NodeMemo:
    """Arrays computed at a grid of nodes, kept by (grid, key) up to ``limit_bytes``.

    Parameters
    ----------
    limit_bytes : int
        The most the kept arrays may hold [B]; the least recently used are dropped first (an
        entry larger than the limit is computed and returned, not kept).
    """

    def __init__(self, limit_bytes: int = DEFAULT_LIMIT_BYTES):
        if not (isinstance(limit_bytes, int) and limit_bytes >= 0):
            raise ValueError(f"limit_bytes={limit_bytes!r} must be a non-negative integer")
        self.limit_bytes = limit_bytes
        self._entries: OrderedDict = OrderedDict()
        self._grids: dict[int, list[np.ndarray]] = {}
        self._bytes = 0
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    def __reduce__(self):
        # a copy or a pickle (a worker process) starts empty: the lock cannot travel
        return (NodeMemo, (self.limit_bytes,))

    @property
    def nbytes(self) -> int:
        """Bytes held by the kept arrays [B]."""
        return self._bytes

    def _grid_id(self, nodes: np.ndarray) -> tuple[int, int]:
        """A key for the grid's content: its hash and its position among grids of that hash."""
        digest = hash((nodes.shape, nodes.tobytes()))
        same = self._grids.setdefault(digest, [])
        for i, known in enumerate(same):
            if known is nodes or np.array_equal(known, nodes):
                return digest, i
        same.append(nodes.copy())
        return digest, len(same) - 1

    def grid(self, nodes) -> GridKey:
        """The key of a grid's content, for several :meth:`get` calls at the same nodes (the
        nodes are read once)."""
        nodes = np.ascontiguousarray(nodes, dtype=float)
        with self._lock:
            return GridKey(self._grid_id(nodes))

    def get(self, nodes, key: Hashable, compute: Callable[[], object]):
        """The value of ``compute()`` for these ``nodes`` and ``key``, from the memo when kept.

        ``nodes`` is an array or its :meth:`grid` key; ``compute`` must depend on nothing but
        the nodes and what ``key`` names.
        """
        grid = nodes if isinstance(nodes, GridKey) else self.grid(nodes)
        with self._lock:
            entry = (grid.ident, key)
            if entry in self._entries:
                self._entries.move_to_end(entry)
                self.hits += 1
                return self._entries[entry]
        value = _readonly(compute())
        size = _nbytes(value)
        with self._lock:
            self.misses += 1
            if size <= self.limit_bytes and entry not in self._entries:
                self._entries[entry] = value
                self._bytes += size
                while self._bytes > self.limit_bytes:
                    _, dropped = self._entries.popitem(last=False)
                    self._bytes -= _nbytes(dropped)
            self._forget_unused_grids()
        return value

    def _forget_unused_grids(self) -> None:
        used = {grid for grid, _ in self._entries}
        for digest in list(self._grids):
            if not any((digest, i) in used for i in range(len(self._grids[digest]))):
                del self._grids[digest]

    def clear(self) -> None:
        """Drop every kept array."""
        with self._lock:
            self._entries.clear()
            self._grids.clear()
            self._bytes = 0
