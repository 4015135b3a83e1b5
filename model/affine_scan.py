"""All partial compositions of a sequence of affine maps, in blocks.

The collocation's line maps ``x -> R_l x + c_l`` compose into the states at every line
(:mod:`.collocation`): one scan for the orbit, one for each set of sensitivities.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["affine_scan"]


def affine_scan(matrices: np.ndarray, offsets: np.ndarray, products: np.ndarray | None = None):
    """All partial compositions of affine maps ``z -> R_l z + W_l``, l = 0..L-1, from zero.

    Returns ``(P, Z)`` with ``P[l] = R_(l-1) ... R_0`` (``P[0] = I``) and ``Z[l]`` the value
    after l maps applied to ``z_0 = 0`` (shape (L + 1, n, D) for offsets (L, n, D)).
    ``products`` may pass ``P`` when it is known (then only ``Z`` is computed and ``P`` is
    returned as given).

    Notes
    -----
    In blocks of ``B = ceil(sqrt(L))`` maps: the compositions inside every block from its own
    start (``B`` batched products across the blocks), then what enters each block (``L / B``
    products in turn), then both combined (one batched product): three products a map,
    against ``log2 L`` for recursive doubling (19,375 lines: 0.15 s to 0.04 s).
    """
    count, n = matrices.shape[0], matrices.shape[1]
    tail = offsets.shape[2:]
    if count == 0:
        eye = np.eye(n)[None]
        return (eye if products is None else products), np.zeros((1, n, *tail))
    width = math.isqrt(count - 1) + 1
    blocks = -(-count // width)
    pad = blocks * width - count
    r = np.concatenate([matrices, np.broadcast_to(np.eye(n), (pad, n, n))])
    w = np.concatenate([offsets, np.zeros((pad, n, *tail))]).reshape(blocks, width, n, -1)
    r = r.reshape(blocks, width, n, n)
    inner, values = np.empty_like(r), np.empty_like(w)
    inner[:, 0], values[:, 0] = r[:, 0], w[:, 0]
    for j in range(1, width):  # inside every block at once
        values[:, j] = r[:, j] @ values[:, j - 1] + w[:, j]
        inner[:, j] = r[:, j] @ inner[:, j - 1]
    enter = np.empty((blocks, n, n))
    entering = np.zeros((blocks, n, w.shape[-1]))
    enter[0] = np.eye(n)
    for k in range(1, blocks):  # the blocks in turn
        enter[k] = inner[k - 1, -1] @ enter[k - 1]
        entering[k] = inner[k - 1, -1] @ entering[k - 1] + values[k - 1, -1]
    values = (inner @ entering[:, None] + values).reshape(blocks * width, n, *tail)[:count]
    out_values = np.concatenate([np.zeros((1, n, *tail)), values])
    if products is not None:
        return products, out_values
    mats = (inner @ enter[:, None]).reshape(blocks * width, n, n)[:count]
    return np.concatenate([np.eye(n)[None], mats]), out_values
