"""The sampled A/B/Z signals an incremental encoder puts out, from its edge times.

The inverse of :mod:`planetias.diagnostics.sampled_edges`, for simulated DAQ recordings: the
line position between two rising edges of A is interpolated linearly in time, A is a square
wave (TTL) or a sine of that position, B lags it by a quarter line, and the index Z is high from
a quarter line before to a quarter line after the rising edge of its line, once a revolution.
"""

from __future__ import annotations

import math

import numpy as np

from ._validation import check_choice, check_nonnegative, check_positive, check_positive_int

__all__ = ["encoder_channels"]

_KINDS = ("ttl", "sine")

#: The channels start this many lines before the first edge (A low, B falling behind) and end
#: this many after the last (A low again, before the next edge).
_LEAD, _TAIL = 0.3, 0.75

#: Most samples per channel (3 float64 channels of 2**27 samples are 3 GB).
_MOST_SAMPLES = 2**27


def _ttl(position, offset, line_k, line_t, rise_time, t):
    """TTL level 0..1, high on the first half of each line starting at ``position = offset``
    mod 1, with linear ramps of ``rise_time`` centred on the edges."""
    shifted = position - offset
    if rise_time == 0:
        return ((shifted - np.floor(shifted)) < 0.5).astype(np.float64)
    line = np.floor(shifted) + offset
    rise_prev = np.interp(line, line_k, line_t)
    fall = np.interp(line + 0.5, line_k, line_t)
    rise_next = np.interp(line + 1.0, line_k, line_t)
    high_half = t < fall
    signed = np.where(
        high_half, np.minimum(t - rise_prev, fall - t), -np.minimum(t - fall, rise_next - t)
    )
    return np.clip(0.5 + signed / rise_time, 0.0, 1.0)


def encoder_channels(
    edge_times,
    ppr: int,
    fs: float,
    *,
    kind: str = "ttl",
    rise_time: float = 0.0,
    noise: float = 0.0,
    index_line: int = 0,
    first_line: int = 0,
    seed: int = 0,
) -> np.ndarray:
    """Sampled A, B and Z channels [V] of an encoder whose A rises at ``edge_times``.

    Parameters
    ----------
    edge_times : array_like, shape (n,)
        Rising edges of A [s], increasing, at least 2; edge ``i`` is line
        ``first_line + i``.
    ppr : int
        Lines per revolution.
    fs : float
        Sample rate [Hz].
    kind : {'ttl', 'sine'}
        A 0-1 V square wave, or a 1 Vpp sine centred on 0.5 V (its rising crossing of 0.5 V at
        the edge).
    rise_time : float
        TTL only: duration of the linear ramp of each edge [s] (0: an ideal step).
    noise : float
        RMS white noise added to every sample, as a fraction of the amplitude (0.5 V).
    index_line : int
        The line at which Z pulses (mod ``ppr``).
    first_line : int
        Line number of the first edge.
    seed : int
        Seed of the noise.

    Returns
    -------
    channels : ndarray, shape (3, n_samples)
        A, B, Z [V], float64; sample ``k`` at ``start_time + k / fs``.
    start_time : float
        Time of the first sample [s]: 0.3 lines before the first edge (or 0), so that the
        channels hold exactly the given edges; they end 0.75 lines after the last.
    """
    ppr = check_positive_int("ppr", ppr)
    fs = check_positive("fs", fs)
    check_choice("kind", kind, _KINDS)
    rise_time = check_nonnegative("rise_time", rise_time)
    noise = check_nonnegative("noise", noise)
    edges = np.asarray(edge_times, dtype=np.float64)
    if edges.ndim != 1 or edges.size < 2 or not np.isfinite(edges).all():
        raise ValueError("edge_times must be 1-D, finite, at least 2 edges")
    if not (np.diff(edges) > 0).all():
        raise ValueError("edge_times must be 1-D, increasing, at least 2 edges")
    if edges[0] < 0:
        raise ValueError(f"edge_times[0]={edges[0]!r} is negative")
    first, last = edges[1] - edges[0], edges[-1] - edges[-2]
    start_time = max(0.0, edges[0] - _LEAD * first)
    span = (edges[-1] + _TAIL * last - start_time) * fs
    n_samples = math.floor(span) + 1 if span < _MOST_SAMPLES else _MOST_SAMPLES + 1
    if n_samples > _MOST_SAMPLES:
        raise ValueError(
            f"{n_samples} samples at {fs=} Hz are more than {_MOST_SAMPLES}: lower the rate "
            "or record fewer revolutions"
        )
    t = start_time + np.arange(n_samples) / fs
    k = np.arange(edges.size, dtype=np.float64)
    # position in lines, extrapolated at the ends
    if kind == "sine" and edges.size >= 4:
        # smooth in time, as a disc's position is: a kink at an edge would bias the fit there
        from scipy.interpolate import CubicSpline

        position = CubicSpline(edges, k)(np.clip(t, edges[0], edges[-1]))
    else:
        position = np.interp(t, edges, k)
    position = np.where(t < edges[0], (t - edges[0]) / first, position)
    position = np.where(t > edges[-1], k[-1] + (t - edges[-1]) / last, position)
    line_of_t = position + first_line
    z_phase = (line_of_t - index_line + 0.25) % ppr
    if kind == "sine":
        a = 0.5 + 0.5 * np.sin(2 * np.pi * position)
        b = 0.5 - 0.5 * np.cos(2 * np.pi * position)
        z = 0.5 + 0.5 * np.cos(np.pi * np.clip(z_phase - 0.25, -1.0, 1.0) / 0.5)
        z = np.where(np.abs(z_phase - 0.25) < 0.5, z, 0.0)
    else:
        # the edge list extended by two lines at each end, for the ramps outside the record
        ext_t = np.concatenate([edges[0] - [2 * first, first], edges, edges[-1] + [last, 2 * last]])
        ext_k = np.concatenate([[-2.0, -1.0], k, k[-1] + [1.0, 2.0]])
        a = _ttl(position, 0.0, ext_k, ext_t, rise_time, t)
        b = _ttl(position, 0.25, ext_k, ext_t, rise_time, t)
        z = (z_phase < 0.5).astype(np.float64)
    channels = np.stack([a, b, z])
    if noise > 0:
        rng = np.random.default_rng(seed)
        channels += 0.5 * noise * rng.standard_normal(channels.shape)
    return channels, start_time
