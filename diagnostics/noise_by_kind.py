"""The noise of an encoder's IAS by kind: white, fixed in angle, and drift.

Three kinds of error sit on the elapsed-time IAS and behave differently under averaging:

* **white** (counter quantization, timing jitter, electronic noise): independent from one
  interval to the next and from one revolution to the next, so the synchronous average of
  ``R`` revolutions lowers it by ``sqrt(R)``;
* **fixed in angle** (the encoder's line-spacing error, and anything else that repeats every
  revolution exactly): the same in every revolution, so averaging leaves it whole; it lives
  only at integer orders;
* **drift** (the speed wandering over the record): slow, below order 1.

:func:`noise_by_kind` separates them from the pulse train itself: the interval sequence, made
relative to the slow trend of the revolutions' mean intervals (which takes the drift out), is
averaged over the revolutions; what the average keeps is the fixed pattern, what it removes is
white. The gear's
own response at integer orders repeats every revolution too and is indistinguishable from a
line pattern in one recording: give its orders as ``protect_orders`` to leave them out of the
pattern (the encoder calibration, ``planetias encoder-calibrate``, separates the two physically).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._validation import check_positive_int
from .encoder import pulse_intervals

__all__ = ["NoiseByKind", "noise_by_kind", "relative_intervals"]


@dataclass(frozen=True)
class NoiseByKind:
    """What :func:`noise_by_kind` found.

    Attributes
    ----------
    mean_speed : float
        Mean speed [rad/s].
    n_revolutions : int
        Whole revolutions used.
    white_rms : float
        RMS white noise of the IAS per interval [rad/s].
    white_rms_averaged : float
        The same in the synchronous average of all revolutions, ``white_rms / sqrt(R)``.
    pattern_rms : float
        RMS of the fixed-in-angle pattern of the IAS [rad/s] (protected orders left out); its
        white-noise share is removed (``white_rms_averaged`` subtracted in quadrature).
    pattern_spectrum : ndarray, shape (ppr // 2 + 1,)
        Amplitude of the pattern at integer orders 0, 1, 2, ... [rad/s] (single-sided).
    white_per_order : float
        RMS amplitude of the white noise at any one order of the whole record's spectrum
        [rad/s]: ``white_rms * sqrt(2 / (R * ppr))``.
    drift_percent : float
        Change of the revolution speed over the record, first to last, by a linear fit
        [% of the mean].
    quantization_rms : float or None
        The counter's share of ``white_rms`` when the times are ticks [rad/s]: the speed
        error of an interval measured as a difference of two floored tick values,
        ``speed * (1 / clock_hz) / (sqrt(6) * interval)``.
    protected_orders : tuple of int
        The integer orders left out of ``pattern_spectrum`` (zero there).
    white_amplitude : float
        RMS amplitude ``2 |c|`` of the white noise at one order of the synchronous average
        [rad/s], ``2 white_rms / sqrt(R ppr)`` (the convention of ``pattern_spectrum``).
    """

    mean_speed: float
    n_revolutions: int
    white_rms: float
    white_rms_averaged: float
    pattern_rms: float
    pattern_spectrum: np.ndarray
    white_per_order: float
    drift_percent: float
    quantization_rms: float | None
    protected_orders: tuple[int, ...] = ()
    white_amplitude: float = math.nan

    def pattern_near(self, order: float, width: int = 20) -> float:
        """RMS amplitude of the fixed pattern at an order [rad/s], from the unprotected integer
        orders within ``width`` of it, its white share taken out.

        A line pattern's spectrum is smooth across orders, so its neighbours say what it puts
        at a protected (gear) order, where the gears' own response hides it.
        """
        k = np.arange(
            max(1, round(order) - width), min(self.pattern_spectrum.size, round(order) + width + 1)
        )
        k = k[~np.isin(k, self.protected_orders)]
        if not k.size:
            return 0.0
        power = float(np.mean(self.pattern_spectrum[k] ** 2)) - self.white_amplitude**2
        return math.sqrt(max(power, 0.0))

    def at_order(self, order: float) -> dict:
        """Noise at one order [rad/s]: the white share, the pattern's (integer orders only)
        and which one limits."""
        white = self.white_per_order
        k = round(order)
        on_line = abs(order - k) < 1e-9 and 0 <= k < self.pattern_spectrum.size
        pattern = float(self.pattern_spectrum[k]) if on_line else 0.0
        return {
            "order": float(order),
            "white_rad_per_s": white,
            "pattern_rad_per_s": pattern,
            "limit": "fixed pattern" if pattern > white else "white noise",
        }

    def to_dict(self) -> dict:
        """Plain JSON data (without the spectrum)."""
        return {
            "mean_speed_rad_per_s": self.mean_speed,
            "revolutions": self.n_revolutions,
            "white_rms_rad_per_s": self.white_rms,
            "white_rms_averaged_rad_per_s": self.white_rms_averaged,
            "white_per_order_rad_per_s": self.white_per_order,
            "pattern_rms_rad_per_s": self.pattern_rms,
            "drift_percent": self.drift_percent,
            "quantization_rms_rad_per_s": self.quantization_rms,
        }


def noise_by_kind(
    times, ppr: int, *, clock_hz: float | None = None, protect_orders=()
) -> NoiseByKind:
    """Separate the white, fixed-in-angle and drifting errors of an encoder's IAS.

    Parameters
    ----------
    times : array_like, shape (n,)
        Clean rising-edge times [s] (or ticks with ``clock_hz``), at least two whole
        revolutions (``2 ppr + 1`` pulses).
    ppr : int
        Pulses per revolution.
    clock_hz : float, optional
        Counter clock [Hz] when ``times`` are ticks.
    protect_orders : array_like, optional
        Integer orders of the gear's own response [cycles/rev], left out of the pattern.

    Returns
    -------
    NoiseByKind

    Raises
    ------
    ValueError
        Fewer than two whole revolutions, or what :func:`pulse_intervals` refuses.

    Notes
    -----
    With ``u[r, j]`` the interval ``j`` of revolution ``r`` divided by the slow trend of the
    intervals (the revolutions' means, interpolated linearly), minus 1, the IAS error is about
    ``-speed * u``. The pattern is the mean of ``u``
    over ``r``; the white variance is the variance of ``u`` about it, times ``R / (R - 1)``.
    """
    ppr = check_positive_int("ppr", ppr)
    t, dt = pulse_intervals(times, clock_hz=clock_hz)
    revolutions = dt.size // ppr
    if revolutions < 2:
        raise ValueError(
            f"noise by kind needs two whole revolutions ({2 * ppr + 1} pulses at {ppr=}); "
            f"got {t.size} pulses"
        )
    u, rev_time = relative_intervals(dt, ppr)
    pattern_u = u.mean(axis=0)
    white_u_var = ((u - pattern_u) ** 2).sum() / ((revolutions - 1) * ppr)
    speed = 2 * math.pi * revolutions / rev_time.sum()
    spectrum = np.fft.rfft(pattern_u) / ppr
    amplitude = np.abs(spectrum) * 2
    amplitude[0] = 0.0  # the mean interval is the speed, not an error
    if ppr % 2 == 0:
        amplitude[-1] /= 2
    protected = []
    for order in np.atleast_1d(np.asarray(protect_orders, dtype=np.float64)):
        k = round(order)
        if abs(order - k) < 1e-6 and 0 <= k < amplitude.size:
            amplitude[k] = 0.0
            protected.append(int(k))
    white = speed * math.sqrt(white_u_var)
    averaged = white / math.sqrt(revolutions)
    # power of the pattern (Parseval on the kept lines), less the white share of the mean
    kept_var = float(np.sum(amplitude**2) / 2)
    pattern_var = max(speed**2 * kept_var - averaged**2, 0.0)
    mid = 0.5 * (np.cumsum(rev_time) + np.concatenate([[0.0], np.cumsum(rev_time)[:-1]]))
    rev_speed = 2 * math.pi / rev_time
    slope = np.polyfit(mid - mid[0], rev_speed, 1)[0]
    drift = float(slope * (mid[-1] - mid[0]) / rev_speed.mean() * 100)
    quantization = None
    if clock_hz is not None:
        interval = 2 * math.pi / (ppr * speed)
        quantization = speed * (1.0 / clock_hz) / (math.sqrt(6) * interval)
    return NoiseByKind(
        mean_speed=speed,
        n_revolutions=revolutions,
        white_rms=white,
        white_rms_averaged=averaged,
        pattern_rms=math.sqrt(pattern_var),
        pattern_spectrum=speed * amplitude,
        white_per_order=white * math.sqrt(2.0 / (revolutions * ppr)),
        drift_percent=drift,
        quantization_rms=quantization,
        protected_orders=tuple(sorted(set(protected))),
        white_amplitude=2.0 * white / math.sqrt(revolutions * ppr),
    )


def relative_intervals(dt: np.ndarray, ppr: int) -> tuple[np.ndarray, np.ndarray]:
    """The intervals of whole revolutions relative to their slow trend, minus 1.

    Parameters
    ----------
    dt : ndarray, shape (n,)
        Pulse intervals [s], at least ``2 ppr``.
    ppr : int
        Pulses per revolution.

    Returns
    -------
    u : ndarray, shape (R, ppr)
        ``dt / trend - 1`` by revolution and interval; the trend is each revolution's mean
        interval at its centre, linear in between and extrapolated at the ends, so that a
        drift leaves no ramp within a revolution (and a whole revolution's sum holds every
        line once: the line pattern does not enter it).
    rev_time : ndarray, shape (R,)
        Duration of each revolution [s].
    """
    revolutions = dt.size // ppr
    flat = dt[: revolutions * ppr]
    rev_time = flat.reshape(revolutions, ppr).sum(axis=1)
    centres = (np.arange(revolutions) + 0.5) * ppr - 0.5
    index = np.arange(flat.size)
    means = rev_time / ppr
    trend = np.interp(index, centres, means)
    first_slope = (means[1] - means[0]) / ppr
    last_slope = (means[-1] - means[-2]) / ppr
    trend = np.where(index < centres[0], means[0] + (index - centres[0]) * first_slope, trend)
    trend = np.where(index > centres[-1], means[-1] + (index - centres[-1]) * last_slope, trend)
    return (flat / trend - 1.0).reshape(revolutions, ppr), rev_time
