"""Encoder edges from sampled channels: a DAQ's record of the TTL or analog A/B/Z signals.

A DAQ that samples the encoder's signals at ``fs`` instead of time-stamping its edges with a
counter leaves the edge detection to software. :func:`threshold_crossings` finds them with a
Schmitt trigger (two levels, so that noise near the threshold cannot make extra edges) and
times each at sub-sample resolution:

* a sharp edge (fewer than 4 samples between the trigger's levels) by the linear
  interpolation of the threshold crossing between the two samples that straddle it: for an
  ideal step the error is uniform over one sample period, ``T_s / sqrt(12)`` rms;
* a smooth edge (a sine encoder, a slow TTL) by a least-squares fit of an odd cubic,
  ``a + b u + d u**3``, to the samples between the two levels, centred on the run: the
  constant is orthogonal to the odd terms on a symmetric run, so the crossing's variance is
  about ``sigma**2 / (M slope**2)`` for ``M`` samples of noise ``sigma``, and the cubic
  term takes the curvature of a sine's flank out of the line's slope.

:func:`quadrature_edges` decodes A/B channels (x1: a count at every crossing of A's reference
position, up on A rising and down on A falling, both with B low) and, with an index channel
Z, the line number of the first edge. Pure numpy, vectorized: 10**7 samples take well under a
second.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._validation import check_choice, check_positive, check_positive_int

__all__ = ["QuadratureEdges", "quadrature_edges", "rising_edges", "threshold_crossings"]

#: Fewest samples strictly between the trigger's levels for the cubic fit; sharper edges are
#: interpolated between the two samples straddling the threshold.
_SMOOTH_EDGE_SAMPLES = 4

#: Powers of the odd polynomial fitted on a smooth edge.
_POWERS = (0, 1, 3)

#: ``shape='auto'`` takes a channel for a sine when this fraction of its samples lies between
#: the trigger's levels (0.34 for a sine and the default levels; a TTL's ramps far less).
_SINE_FRACTION = 0.25

_SHAPES = ("auto", "edge", "sine")

#: Edges fitted per batch (bounds the memory of the gathered windows; the sine fit's windows
#: of a whole line are kept small enough for the cache: 256 edges ran 1.5x faster than 4096).
_BATCH = 1 << 14
_SINE_BATCH = 256


def _levels(x: np.ndarray, threshold, hysteresis) -> tuple[float, float, float]:
    """Threshold and the trigger's low and high levels.

    Defaults from the two levels of the channel: the means of the samples below and above the
    midpoint of its extremes (a noisy extreme moves the midpoint, not those means).
    """
    if threshold is None or hysteresis is None:
        lo_x, hi_x = float(x.min()), float(x.max())
        if not hi_x > lo_x:
            raise ValueError(
                f"the channel is flat (every sample {lo_x!r}): no edges; give threshold and "
                "hysteresis"
            )
        upper = x > 0.5 * (lo_x + hi_x)
        n_upper = int(np.count_nonzero(upper))
        total = float(x.sum())
        hi_level = float(x[upper].sum()) / n_upper
        lo_level = (total - hi_level * n_upper) / (x.size - n_upper)
    if threshold is None:
        threshold = 0.5 * (lo_level + hi_level)
    elif isinstance(threshold, bool) or not math.isfinite(float(threshold)):
        raise ValueError(f"{threshold=} must be a finite number")
    if hysteresis is None:
        hysteresis = 0.8 * (hi_level - lo_level)
    else:
        hysteresis = check_positive("hysteresis", hysteresis)
    threshold = float(threshold)
    return threshold, threshold - 0.5 * hysteresis, threshold + 0.5 * hysteresis


def _trigger_runs(x: np.ndarray, low: float, high: float):
    """Schmitt-trigger transitions: for each, the last sample on the old side and the first on
    the new (inclusive run ends), and whether it rises."""
    state = (x >= high).astype(np.int8) - (x <= low).astype(np.int8)
    settled = np.flatnonzero(state)
    if settled.size < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, bool)
    s = state[settled]
    change = np.flatnonzero(s[1:] != s[:-1])
    return settled[change], settled[change + 1], s[change + 1] > 0


def _sharp_times(x, start, stop, threshold):
    """Linear interpolation between the last sample on the old side of the threshold and the
    one after it, within each run (at most ``_SMOOTH_EDGE_SAMPLES + 1`` samples long)."""
    span = _SMOOTH_EDGE_SAMPLES + 2
    offsets = np.arange(span)
    idx = np.minimum(start[:, None] + offsets, stop[:, None])
    values = x[idx]
    rising = x[stop] > x[start]
    below = np.where(rising[:, None], values < threshold, values > threshold)
    below &= idx < stop[:, None]
    # last sample on the old side: the run's first sample is on it by construction
    last = span - 1 - np.argmax(below[:, ::-1], axis=1)
    j = start + last
    x0, x1 = x[j], x[j + 1]
    fraction = (threshold - x0) / (x1 - x0)
    return j + np.clip(fraction, 0.0, 1.0)


def _fit_crossings(x, threshold, centre, half):
    """Threshold crossing [samples] of an odd polynomial ``c0 + c1 u + c3 u**3 + c5 u**5``,
    ``u = (k - centre) / half``, fitted by least squares to the samples within ``half`` of
    ``centre`` (trapezoidal weights whose fractional ends keep the window symmetric)."""
    width = int(np.ceil(2 * half.max())) + 3
    idx = np.floor(centre - half - 1).astype(np.int64)[:, None] + np.arange(width)
    w = np.clip(half[:, None] + 0.5 - np.abs(idx - centre[:, None]), 0.0, 1.0)
    w[(idx < 0) | (idx >= x.size)] = 0.0
    idx = np.clip(idx, 0, x.size - 1)
    u = (idx - centre[:, None]) / half[:, None]
    y = (x[idx] - threshold) * w
    powers = _POWERS
    basis = [u**p for p in powers]
    matrix = np.empty((centre.size, len(powers), len(powers)))
    rhs = np.empty((centre.size, len(powers)))
    for i, bi in enumerate(basis):
        rhs[:, i] = (y * bi).sum(1)
        for j in range(i, len(powers)):
            matrix[:, i, j] = matrix[:, j, i] = (w * bi * basis[j]).sum(1)
    coef = np.linalg.solve(matrix, rhs[..., None])[..., 0]
    slope = np.stack([p * coef[:, i] for i, p in enumerate(powers)], -1)
    root = -coef[:, 0] / coef[:, 1]
    for _ in range(4):
        value = sum(coef[:, i] * root**p for i, p in enumerate(powers))
        deriv = sum(slope[:, i] * root ** max(p - 1, 0) for i, p in enumerate(powers))
        root = root - value / deriv
    return centre + np.clip(root, -1.0, 1.0) * half


def _smooth_times(x, start, stop, threshold, max_fit):
    """A fit centred on each run, then one re-centred on the crossing it found."""
    out = np.empty(start.size)
    for lo in range(0, start.size, _BATCH):
        a, b = start[lo : lo + _BATCH], stop[lo : lo + _BATCH]
        half = np.minimum(0.5 * (b - a), 0.5 * max_fit)
        centre = _fit_crossings(x, threshold, 0.5 * (a + b), half)
        out[lo : lo + _BATCH] = _fit_crossings(x, threshold, centre, half)
    return out


def _sine_times(x, coarse, rising, wanted, max_fit):
    """Midline crossing of ``c + a sin(w u) + b cos(w u)`` fitted over one period centred on
    each coarse crossing, for the edges marked ``wanted``; the period is the mean spacing of
    the neighbouring edges of the same sense. The crossing is of the fitted sine's own midline
    ``c``: a threshold a little off the channel's midline would shift rising and falling edges
    in opposite directions."""
    out = coarse.copy()
    for sense in (True, False):
        same = np.flatnonzero(rising == sense)
        if same.size < 2 or not wanted[same].any():
            continue
        c = coarse[same]
        period = np.empty(c.size)
        period[1:-1] = 0.5 * (c[2:] - c[:-2])
        period[0], period[-1] = c[1] - c[0], c[-1] - c[-2]
        period = np.minimum(period, float(max_fit))
        keep = wanted[same]
        same, c, period = same[keep], c[keep], period[keep]
        for lo in range(0, c.size, _SINE_BATCH):
            cc, pp = c[lo : lo + _SINE_BATCH], period[lo : lo + _SINE_BATCH]
            half = 0.5 * pp
            width = int(np.ceil(pp.max())) + 3
            first = np.floor(cc - half - 1).astype(np.int64)
            idx = first[:, None] + np.arange(width)
            w = np.clip(half[:, None] + 0.5 - np.abs(idx - cc[:, None]), 0.0, 1.0)
            w[(idx < 0) | (idx >= x.size)] = 0.0
            np.clip(idx, 0, x.size - 1, out=idx)
            omega = 2 * np.pi / pp
            # exp(i w (k - centre)) along each window by a running product of exp(i w)
            steps = np.empty((cc.size, width), dtype=np.complex128)
            steps[:, 0] = np.exp(1j * omega * (first - cc))
            steps[:, 1:] = np.exp(1j * omega)[:, None]
            rotor = np.cumprod(steps, axis=1)
            values = np.empty((cc.size, 4, width))
            values[:, 0] = 1.0
            values[:, 1] = rotor.imag
            values[:, 2] = rotor.real
            values[:, 3] = x[idx]
            weighted = values[:, :3] * w[:, None, :]
            sums = np.matmul(weighted, values.transpose(0, 2, 1))
            solved = np.linalg.solve(sums[:, :, :3], sums[:, :, 3:])[..., 0]
            k1, k2 = solved[:, 1], solved[:, 2]
            angle = 0.0 if sense else np.pi
            offset = np.angle(np.exp(1j * (angle - np.arctan2(k2, k1))))
            out[same[lo : lo + _SINE_BATCH]] = cc + offset / omega
    return out


def threshold_crossings(
    x,
    fs: float,
    *,
    threshold: float | None = None,
    hysteresis: float | None = None,
    direction: str = "rising",
    shape: str = "auto",
    max_fit: int = 1024,
    axis: int = -1,
):
    """Edge times of a sampled channel at sub-sample resolution, with hysteresis.

    Parameters
    ----------
    x : array_like
        The sampled channel [V or ADC counts], samples along ``axis``; sample ``k`` is at time
        ``k / fs``. More than one dimension: one result per channel (the other axes in C
        order), as a list.
    fs : float
        Sample rate [Hz].
    threshold : float, optional
        Level whose crossing is the edge [unit of x]. Default: midway between the 1st and 99th
        percentiles of the channel.
    hysteresis : float, optional
        Distance between the Schmitt trigger's two levels ``threshold -/+ hysteresis / 2``
        [unit of x]: an edge counts once the signal has gone from below the low level to above
        the high one (rising). Must exceed the noise's peak-to-peak. Default: 80 % of the
        1st-to-99th percentile swing (levels at 10 % and 90 %).
    direction : {'rising', 'falling', 'both'}
        Which edges.
    shape : {'auto', 'edge', 'sine'}
        ``'edge'``: each edge on its own (interpolated when sharp, an odd cubic over the samples
        between the levels when smooth); ``'sine'``: a sine encoder's channel, each crossing from
        a sine fitted over one line period centred on it (offset, amplitude and phase by linear
        least squares, the period from the neighbouring edges), which uses both flanks and
        gets closest to the noise floor; ``'auto'`` (default): ``'sine'`` when more than 40 %
        of the samples lie between the levels, else ``'edge'``.
    max_fit : int
        Most samples fitted on one edge (default 1024), centred on it.
    axis : int
        The sample axis.

    Returns
    -------
    times : ndarray, shape (n_edges,)
        Edge times [s], increasing (a list of them for more than one channel).
    rising : ndarray of bool, shape (n_edges,)
        With ``direction='both'`` only (then a ``(times, rising)`` tuple): True for rising
        edges.

    Raises
    ------
    ValueError
        ``fs`` not positive, a flat channel when levels must be derived, non-finite samples
        (naming the first), an unknown ``direction``.

    Notes
    -----
    Edge time errors measured in ``tests/diagnostics/test_sampled_edges.py``: a sharp TTL
    channel sampled at 2 MHz with 1 % noise, 1.0 ``T_s / sqrt(12)`` rms; a 1 Vpp sine
    channel with 1 % noise (of its amplitude) at 267 samples a line, 0.04 ``T_s`` rms.
    """
    fs = check_positive("fs", fs)
    check_choice("direction", direction, ("rising", "falling", "both"))
    check_choice("shape", shape, _SHAPES)
    max_fit = check_positive_int("max_fit", max_fit, minimum=4)
    arr = np.asarray(x)
    if arr.ndim == 0:
        raise ValueError("x must be at least one-dimensional, got a scalar")
    if not (np.issubdtype(arr.dtype, np.number) or arr.dtype == np.bool_) or np.iscomplexobj(arr):
        raise ValueError(f"x must be real numbers, got dtype {arr.dtype}")
    if not -arr.ndim <= axis < arr.ndim:
        raise ValueError(f"{axis=} is out of range for x with {arr.ndim} dimension(s)")
    if arr.ndim > 1:
        moved = np.moveaxis(arr, axis, -1)
        flat = moved.reshape(-1, moved.shape[-1])
        return [
            threshold_crossings(
                row,
                fs,
                threshold=threshold,
                hysteresis=hysteresis,
                direction=direction,
                shape=shape,
                max_fit=max_fit,
            )
            for row in flat
        ]
    signal = arr.astype(np.float64, copy=False)
    finite = np.isfinite(signal)
    if not finite.all():
        k = int(np.argmin(finite))
        raise ValueError(f"x[{k}]={float(signal[k])!r} is not finite")
    if signal.size < 2:
        raise ValueError(f"x has {signal.size} sample(s); at least 2 are needed")
    thr, low, high = _levels(signal, threshold, hysteresis)
    start, stop, rising = _trigger_runs(signal, low, high)
    if shape == "auto":
        between = np.count_nonzero((signal > low) & (signal < high))
        shape = "sine" if between > _SINE_FRACTION * signal.size else "edge"
    wanted = np.ones(start.size, bool) if direction == "both" else rising == (direction == "rising")
    if shape == "sine":
        position = _sine_times(signal, 0.5 * (start + stop), rising, wanted, max_fit)
    else:
        smooth = (stop - start - 1 >= _SMOOTH_EDGE_SAMPLES) & wanted
        position = np.zeros(start.size)
        sharp = ~smooth & wanted
        if sharp.any():
            position[sharp] = _sharp_times(signal, start[sharp], stop[sharp], thr)
        if smooth.any():
            position[smooth] = _smooth_times(signal, start[smooth], stop[smooth], thr, max_fit)
    if direction != "both":
        keep = rising if direction == "rising" else ~rising
        position, rising = position[keep], rising[keep]
    times = position / fs
    return (times, rising) if direction == "both" else times


def rising_edges(x, fs: float, **kwargs) -> np.ndarray:
    """Rising-edge times [s] of a sampled channel: :func:`threshold_crossings` with
    ``direction='rising'`` (same parameters)."""
    return threshold_crossings(x, fs, direction="rising", **kwargs)


@dataclass(frozen=True)
class QuadratureEdges:
    """What :func:`quadrature_edges` decoded.

    Attributes
    ----------
    times : ndarray, shape (n,)
        Time of every crossing of a line's reference position (A's edge with B low) [s].
    direction : ndarray of int8, shape (n,)
        +1 where the shaft crossed it forwards (A rising), -1 backwards (A falling).
    count : ndarray of int64, shape (n,)
        Line count after each crossing, from 0 before the first.
    index_times : ndarray
        Rising edges of the index channel [s] (empty without one).
    first_line : int or None
        Line number of the first crossing counted from the first index pulse (0 is the line
        at the index), modulo ``ppr`` when given; None without an index pulse inside the
        record.
    """

    times: np.ndarray
    direction: np.ndarray
    count: np.ndarray
    index_times: np.ndarray
    first_line: int | None

    @property
    def monotonic(self) -> bool:
        """True when the shaft never changed direction."""
        return bool(np.all(self.direction == self.direction[:1]))


def _state_at(x, low, high, samples):
    """Schmitt state (True high) of channel ``x`` at sample indices ``samples``."""
    state = (x >= high).astype(np.int8) - (x <= low).astype(np.int8)
    settled = np.flatnonzero(state)
    if settled.size == 0:
        raise ValueError("channel B never leaves the band between its trigger levels")
    at = np.searchsorted(settled, samples, side="right") - 1
    return state[settled[np.maximum(at, 0)]] > 0


def quadrature_edges(
    a,
    b,
    fs: float,
    *,
    index=None,
    ppr: int | None = None,
    threshold: float | None = None,
    hysteresis: float | None = None,
) -> QuadratureEdges:
    """Decode sampled A/B quadrature channels (x1, with direction) and an index channel.

    Parameters
    ----------
    a, b : array_like, shape (n,)
        The A and B channels, same length, same rate; forwards, A leads B by a quarter line.
    fs : float
        Sample rate [Hz].
    index : array_like, shape (n,), optional
        The index (Z) channel: one pulse per revolution (a flat one, of a record shorter
        than a revolution, has none).
    ppr : int, optional
        Lines per revolution: ``first_line`` is taken modulo it.
    threshold, hysteresis : float, optional
        Trigger levels of every channel (:func:`threshold_crossings`); default: each channel's
        own.

    Returns
    -------
    QuadratureEdges

    Raises
    ------
    ValueError
        Channels of different lengths, and whatever :func:`threshold_crossings` refuses.
    """
    a, b = np.asarray(a), np.asarray(b)
    if a.ndim != 1 or a.shape != b.shape:
        raise ValueError(f"a and b must be 1-D of the same length, got {a.shape} and {b.shape}")
    if ppr is not None:
        ppr = check_positive_int("ppr", ppr)
    t, rising = threshold_crossings(
        a, fs, threshold=threshold, hysteresis=hysteresis, direction="both"
    )
    b64 = b.astype(np.float64, copy=False)
    if not np.isfinite(b64).all():
        k = int(np.argmin(np.isfinite(b64)))
        raise ValueError(f"b[{k}]={float(b64[k])!r} is not finite")
    _, b_low, b_high = _levels(b64, threshold, hysteresis)
    b_high_at = _state_at(b64, b_low, b_high, np.floor(t * fs).astype(np.int64))
    keep = ~b_high_at
    times, up = t[keep], rising[keep]
    direction = np.where(up, 1, -1).astype(np.int8)
    count = np.cumsum(direction, dtype=np.int64)
    index_times = np.zeros(0)
    first_line = None
    if index is not None:
        z = np.asarray(index)
        if z.shape != a.shape:
            raise ValueError(f"index must have the shape of a {a.shape}, got {z.shape}")
        flat = z.size == 0 or np.ptp(z) == 0  # no index pulse in a short record
        index_times = (
            np.zeros(0)
            if flat and threshold is None
            else rising_edges(z, fs, threshold=threshold, hysteresis=hysteresis)
        )
        if index_times.size and times.size:
            # the line at the index: the first crossing at or after the index pulse
            before = int(np.searchsorted(times, index_times[0]))
            line = -int(count[before - 1]) if before else 0
            first_line = line % ppr if ppr is not None else line
    return QuadratureEdges(times, direction, count, index_times, first_line)
