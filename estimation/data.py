"""The measured carrier IAS on the encoder's lines and its periodic average.

A recording is the list of the carrier encoder's rising-edge times. The elapsed-time IAS of
the interval between two consecutive edges belongs to the line that ends it: with the first
edge at line ``first_line`` the n - 1 intervals end at lines ``first_line + 1 ... first_line
+ n - 1``. Line ``k`` sits at the nominal carrier angle ``2 pi k / PPR`` (plus the encoder's
angular offset, a nuisance unknown of the fit). Recordings written by ``planetias record``
start at line 2; an encoder with an index pulse starts wherever the index says. What a
recording offers for identification is judged in :mod:`.recording_quality`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from planetias.diagnostics import NoiseByKind, ias_from_pulse_times

__all__ = [
    "MeasuredIAS",
    "PeriodicAverage",
    "noise_spectrum",
    "period_scatter_noise",
]


@dataclass(frozen=True)
class MeasuredIAS:
    """Elapsed-time IAS of each line interval of a recording.

    Attributes
    ----------
    speed : ndarray (m,)
        Mean carrier speed over each line interval [rad/s].
    end_line : ndarray of int (m,)
        Encoder line that ends each interval [-].
    ppr : int
        Lines per carrier revolution [-].
    source : str
        Where the recording came from.
    noise : NoiseByKind or None
        The encoder noise by kind of the pulse train it came from
        (:func:`planetias.diagnostics.noise_by_kind`, the gear orders protected); with it,
        :func:`assess_recording` weighs each order against the noise really there.
    """

    speed: np.ndarray
    end_line: np.ndarray
    ppr: int
    source: str = "<recording>"
    noise: NoiseByKind | None = None

    def __post_init__(self) -> None:
        speed = np.asarray(self.speed, dtype=float)
        lines = np.asarray(self.end_line)
        if speed.ndim != 1 or lines.shape != speed.shape:
            raise ValueError(
                f"speed {speed.shape} and end_line {lines.shape} must be 1-D of equal length"
            )
        if not np.isfinite(speed).all() or (speed <= 0).any():
            k = int(np.argmin(np.isfinite(speed) & (speed > 0)))
            raise ValueError(f"speed[{k}]={float(speed[k])!r} must be finite and positive [rad/s]")
        if isinstance(self.ppr, bool) or int(self.ppr) != self.ppr or self.ppr < 16:
            raise ValueError(f"ppr={self.ppr!r} must be an integer >= 16")
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "end_line", lines.astype(np.int64))

    @classmethod
    def from_pulse_times(
        cls,
        times,
        ppr: int,
        *,
        clock_hz: float | None = None,
        first_line: int = 1,
        source: str = "<recording>",
    ) -> MeasuredIAS:
        """IAS of a recording's rising-edge times (seconds, or ticks with ``clock_hz``).

        Parameters
        ----------
        times : array_like (n,)
            Rising-edge times [s], or integer counter ticks with ``clock_hz`` [Hz].
        ppr : int
            Lines per revolution [-].
        clock_hz : float, optional
            Counter clock [Hz] when ``times`` are ticks.
        first_line : int
            Encoder line of the first edge [-] (``planetias record`` writes line 2 first).
        source : str
            Where the recording came from (for messages).
        """
        if isinstance(first_line, bool) or int(first_line) != first_line:
            raise ValueError(f"first_line={first_line!r} must be an integer")
        ias = ias_from_pulse_times(times, ppr, clock_hz=clock_hz)
        lines = int(first_line) + 1 + np.arange(ias.speed.size)
        return cls(ias.speed, lines, int(ppr), source)

    @property
    def size(self) -> int:
        """Number of line intervals."""
        return int(self.speed.size)

    def without_drift(self, lines_per_period: int, degree: int = 2) -> tuple[MeasuredIAS, float]:
        """The record with a slow drift of its mean speed divided out, and the drift [%].

        The mean IAS of each whole excitation period (which holds every periodic component
        of the gear set whole, so none leaks into it) is fitted by a polynomial of
        ``degree`` in the line number, at most one less than the periods; every interval is
        scaled by ``mean / trend``. Scaling rather than subtracting: the IAS of a carrier
        turning at Omega is ``Omega (1 + d theta_c / d phi)``, so its fluctuation scales with
        the speed. Without this, a speed drifting by 1 % over the record put 0.09 rad/s into
        the period scatter (the noise estimate) against a 0.05 rad/s fluctuation.

        Returns
        -------
        (MeasuredIAS, float)
            The corrected record, and the trend's peak-to-peak change [% of the mean]
            (0 when the record holds fewer than three whole periods: nothing is changed).
        """
        lines = int(lines_per_period)
        periods = self.size // lines
        if periods < 3:
            return self, 0.0
        means = self.speed[: periods * lines].reshape(periods, lines).mean(axis=1)
        centres = self.end_line[0] + lines * (np.arange(periods) + 0.5) - 0.5
        order = min(int(degree), periods - 1)
        span = float(self.end_line[-1] - self.end_line[0]) or 1.0
        origin = float(self.end_line[0])
        coefficients = np.polyfit((centres - origin) / span, means, order)
        trend = np.polyval(coefficients, (self.end_line - origin) / span)
        mean = float(self.speed.mean())
        if not (np.isfinite(trend).all() and (trend > 0).all()):
            return self, math.nan
        drift = 100.0 * float(trend.max() - trend.min()) / mean
        corrected = self.speed * (mean / trend)
        return dataclasses.replace(self, speed=corrected), drift

    @property
    def revolutions(self) -> float:
        """Carrier revolutions spanned [-]."""
        return self.size / self.ppr

    def periodic_average(self, lines_per_period: int, partial: bool = False) -> PeriodicAverage:
        """Average the intervals by their line modulo ``lines_per_period``.

        Every phase of the period gets the mean of all its intervals (a partial last period
        included), with its count; see :class:`PeriodicAverage`. With ``partial`` a record
        shorter than the period is averaged too: the phases it does not reach have a count
        of 0 (and a mean of 0, weighed 0 by :meth:`PeriodicAverage.weights`).
        """
        lines = int(lines_per_period)
        if lines < 2:
            raise ValueError(f"lines_per_period={lines_per_period!r} must be >= 2")
        if self.size < lines and not partial:
            raise ValueError(
                f"{self.source}: {self.size} line intervals are fewer than one excitation "
                f"period ({lines} lines)"
            )
        phase = np.mod(self.end_line, lines)
        counts = np.bincount(phase, minlength=lines).astype(float)
        sums = np.bincount(phase, weights=self.speed, minlength=lines)
        mean = np.divide(sums, counts, out=np.zeros(lines), where=counts > 0)
        deviation = self.speed - mean[phase]
        within = float(np.sum(deviation**2))
        return PeriodicAverage(mean, counts, within, self.size, noise_spectrum(deviation, lines))


def noise_spectrum(deviation: np.ndarray, lines: int) -> np.ndarray | None:
    """Power spectrum of the noise from deviations about the phase means (Welch, L-long).

    The deviations of the intervals from their phase means are the record's noise (minus
    its own mean at each phase, a loss of one in P of its variance, restored). Averaging
    ``|FFT|^2 / L`` over the record's whole L-long segments gives the spectrum at the
    period's L frequencies, in FFT order, normalised so that its mean is the variance of
    one interval's noise [rad^2/s^2]. Jitter on the edges makes it rise towards the
    encoder's Nyquist order (differenced white noise), where a white-noise covariance would
    under-state the uncertainty of what lives there; see :func:`.uncertainty.covariance`.
    Returns None with fewer than two whole segments.
    """
    d = np.asarray(deviation, dtype=float)
    segments = d.size // int(lines)
    if segments < 2:
        return None
    rows = d[: segments * lines].reshape(segments, lines)
    power = np.mean(np.abs(np.fft.fft(rows, axis=1)) ** 2, axis=0) / lines
    periods = d.size / lines
    return power * periods / max(periods - 1.0, 1.0)


@dataclass(frozen=True)
class PeriodicAverage:
    """The IAS averaged over the excitation period, phase by phase.

    Attributes
    ----------
    mean : ndarray (L,)
        Mean IAS of the intervals ending at lines ``j (mod L)``, j = 0..L-1 [rad/s] (0 at a
        phase without an interval).
    counts : ndarray (L,)
        Intervals averaged into each phase [-].
    within_sum_of_squares : float
        Sum of squared deviations of the intervals from their phase mean [rad^2/s^2].
    n_samples : int
        Intervals of the record [-].
    spectrum : ndarray (L,) or None
        Power spectrum of one interval's noise at the L frequencies of the period (FFT
        order), normalised so that its mean is the noise variance [rad^2/s^2]
        (:func:`noise_spectrum`); None with fewer than two periods.
    """

    mean: np.ndarray
    counts: np.ndarray
    within_sum_of_squares: float
    n_samples: int
    spectrum: np.ndarray | None = None

    @property
    def lines(self) -> int:
        """Lines per period L."""
        return int(self.mean.size)

    @property
    def periods(self) -> float:
        """Periods averaged (mean count over the phases the record reaches) [-]."""
        return float(self.counts.sum() / self.observed)

    @property
    def observed(self) -> int:
        """Phases that hold an interval (all L but for a partial average) [-]."""
        return int(np.count_nonzero(self.counts))

    def weights(self, noise: float, floor: float = 0.0) -> np.ndarray:
        """``1 / sigma`` of each phase mean for ``noise`` of one interval and the model's
        ``floor`` [s/rad]: ``1 / sqrt(noise^2 / count + floor^2)``, 0 where no interval is."""
        held = self.counts > 0
        variance = np.full(self.lines, np.inf)
        variance[held] = noise**2 / self.counts[held] + floor**2
        return 1.0 / np.sqrt(variance)

    @property
    def noise_rms(self) -> float | None:
        """RMS noise of one interval from the scatter about the phase means [rad/s].

        None with fewer than two periods (no scatter to see).
        """
        dof = self.n_samples - self.observed
        if dof < max(10, self.observed // 10):
            return None
        return math.sqrt(self.within_sum_of_squares / dof)


def period_scatter_noise(data: MeasuredIAS, average: PeriodicAverage) -> float:
    """RMS noise of one interval from the scatter about ``average`` [rad/s], robustly: a
    transient at the start of the record (multiple shooting fits it) is not noise, and the
    median absolute deviation ignores what lives in a minority of the record."""
    phase = np.mod(data.end_line, average.lines)
    deviation = data.speed - average.mean[phase]
    periods = average.periods
    return 1.4826 * float(np.median(np.abs(deviation))) * math.sqrt(periods / (periods - 1.0))
