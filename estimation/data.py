"""The measured carrier IAS on the encoder's lines, its periodic average, and its quality.

A recording is the list of the carrier encoder's rising-edge times. The elapsed-time IAS of
the interval between two consecutive edges belongs to the line that ends it: with the first
edge at line ``first_line`` the n - 1 intervals end at lines ``first_line + 1 ... first_line
+ n - 1``. Line ``k`` sits at the nominal carrier angle ``2 pi k / PPR`` (plus the encoder's
angular offset, a nuisance unknown of the fit). Recordings written by ``planetias record``
start at line 2; an encoder with an index pulse starts wherever the index says.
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
    "RecordingError",
    "RecordingMismatchError",
    "RecordingQuality",
    "assess_recording",
    "noise_spectrum",
]


class RecordingError(ValueError):
    """A recording too short or too noisy to identify anything; ``quality`` says why."""

    def __init__(self, message: str, quality: RecordingQuality | None = None):
        super().__init__(message)
        self.quality = quality


class RecordingMismatchError(RecordingError):
    """A recording whose lines say it is not of the gear set being fitted.

    ``check`` is the :class:`planetias.diagnostics.GearOrdersCheck` behind it.
    """

    def __init__(self, message: str, check=None):
        super().__init__(message, None)
        self.check = check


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

    def periodic_average(self, lines_per_period: int) -> PeriodicAverage:
        """Average the intervals by their line modulo ``lines_per_period``.

        Every phase of the period gets the mean of all its intervals (a partial last period
        included), with its count; see :class:`PeriodicAverage`.
        """
        lines = int(lines_per_period)
        if lines < 2:
            raise ValueError(f"lines_per_period={lines_per_period!r} must be >= 2")
        if self.size < lines:
            raise ValueError(
                f"{self.source}: {self.size} line intervals are fewer than one excitation "
                f"period ({lines} lines)"
            )
        phase = np.mod(self.end_line, lines)
        counts = np.bincount(phase, minlength=lines).astype(float)
        sums = np.bincount(phase, weights=self.speed, minlength=lines)
        mean = sums / counts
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
        Mean IAS of the intervals ending at lines ``j (mod L)``, j = 0..L-1 [rad/s].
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
        """Periods averaged (mean count) [-]."""
        return float(self.counts.mean())

    @property
    def noise_rms(self) -> float | None:
        """RMS noise of one interval from the scatter about the phase means [rad/s].

        None with fewer than two periods (no scatter to see).
        """
        dof = self.n_samples - self.lines
        if dof < max(10, self.lines // 10):
            return None
        return math.sqrt(self.within_sum_of_squares / dof)


@dataclass(frozen=True)
class RecordingQuality:
    """What a recording offers for identification, with the figures behind a refusal.

    Attributes
    ----------
    intervals : int
        Line intervals [-].
    revolutions : float
        Carrier revolutions [-].
    periods : float
        Excitation periods [-].
    lines_per_period : int
        Lines per excitation period [-].
    mean_speed : float
        Mean carrier IAS [rad/s].
    noise_rms : float
        RMS noise of one interval [rad/s] (from the scatter about the period average, or from
        second differences when the record is shorter than two periods).
    noise_method : str
        ``'period scatter (median absolute deviation)'`` (robust to a transient in a
        minority of the record) or ``'second differences'``.
    average_noise_rms : float
        RMS noise of one sample of the period average [rad/s].
    abnormal_order, mesh_order : float
        The sun-fault (abnormal) and meshing orders [1/rev].
    abnormal_amplitude, mesh_amplitude : float
        Amplitudes of the period average at those orders [rad/s].
    snr_abnormal, snr_mesh : float
        Those amplitudes over the rms amplitude of noise alone at one order [-].
    identifiable : bool
        False when neither order stands out of the noise (both SNRs below
        :data:`MIN_SNR`), or the record is shorter than one excitation period.
    reason : str
        Why not, in words ('' when identifiable).
    noise_at_orders : tuple of dict
        With the recording's noise by kind: at the abnormal and the meshing order, the white
        noise's and the fixed pattern's rms amplitude there [rad/s] and which limits
        (``()`` without).
    limiting_noise : str
        ``'white noise'`` or ``'fixed pattern'`` at the abnormal order ('' without).
    """

    intervals: int
    revolutions: float
    periods: float
    lines_per_period: int
    mean_speed: float
    noise_rms: float
    noise_method: str
    average_noise_rms: float
    abnormal_order: float
    mesh_order: float
    abnormal_amplitude: float
    mesh_amplitude: float
    snr_abnormal: float
    snr_mesh: float
    identifiable: bool
    reason: str
    noise_at_orders: tuple = ()
    limiting_noise: str = ""


MIN_SNR = 3.0
"""An order line below this SNR is indistinguishable from noise [-]."""


def _line_amplitude(average: np.ndarray, order: float, ppr: int) -> float | None:
    cycles = order * average.size / ppr
    if abs(cycles - round(cycles)) > 1e-9 or round(cycles) < 1:
        return None
    k = np.arange(average.size)
    coefficient = np.mean(average * np.exp(-2j * np.pi * round(cycles) * k / average.size))
    return float(2.0 * abs(coefficient))


def period_scatter_noise(data: MeasuredIAS, average: PeriodicAverage) -> float:
    """RMS noise of one interval from the scatter about ``average`` [rad/s], robustly: a
    transient at the start of the record (multiple shooting fits it) is not noise, and the
    median absolute deviation ignores what lives in a minority of the record."""
    phase = np.mod(data.end_line, average.lines)
    deviation = data.speed - average.mean[phase]
    periods = average.periods
    return 1.4826 * float(np.median(np.abs(deviation))) * math.sqrt(periods / (periods - 1.0))


def assess_recording(
    data: MeasuredIAS, lines_per_period: int, abnormal_order: float, mesh_order: float
) -> RecordingQuality:
    """Say whether a recording can identify anything, with the numbers.

    Parameters
    ----------
    data : MeasuredIAS
        The recording's IAS.
    lines_per_period : int
        Encoder lines per excitation period (625 for the paper's set at 2500 PPR).
    abnormal_order, mesh_order : float
        Sun-fault and meshing orders [1/rev] (12 and 84 for Table 1).

    Returns
    -------
    RecordingQuality
        Never raises for a poor record: ``identifiable`` and ``reason`` say it.
    """
    lines = int(lines_per_period)
    mean_speed = float(data.speed.mean())
    if data.size < lines:
        return RecordingQuality(
            data.size,
            data.revolutions,
            data.size / lines,
            lines,
            mean_speed,
            math.nan,
            "none",
            math.nan,
            abnormal_order,
            mesh_order,
            math.nan,
            math.nan,
            0.0,
            0.0,
            False,
            f"{data.size} line intervals ({data.revolutions:.3g} carrier revolutions) are "
            f"fewer than one excitation period ({lines} lines): the model's signal does not "
            "repeat even once",
        )
    average = data.periodic_average(lines)
    noise = average.noise_rms
    method = "period scatter"
    if noise is not None:
        noise = period_scatter_noise(data, average)
        method = "period scatter (median absolute deviation)"
    if noise is None:
        second = np.diff(data.speed, 2)
        noise = float(np.std(second) / math.sqrt(6.0))
        method = "second differences"
    average_noise = noise / math.sqrt(average.periods)
    floor = 2.0 * average_noise / math.sqrt(lines)  # rms |amplitude| of noise at one order
    fluctuation = average.mean - average.mean.mean()
    amplitudes = [_line_amplitude(fluctuation, o, data.ppr) for o in (abnormal_order, mesh_order)]
    amplitudes = [math.nan if a is None else a for a in amplitudes]
    floors = [floor, floor]
    by_order: tuple = ()
    if data.noise is not None:
        by_order = tuple(_noise_at(data.noise, o) for o in (abnormal_order, mesh_order))
        floors = [math.hypot(n["white_rad_per_s"], n["pattern_rad_per_s"]) for n in by_order]
    snr = [a / f if f > 0 else math.inf for a, f in zip(amplitudes, floors, strict=True)]
    snr = [0.0 if math.isnan(s) else s for s in snr]
    ok = max(snr) >= MIN_SNR
    reason = ""
    if not ok:
        if by_order:  # the white noise and the fixed pattern, each where it acts
            white = data.noise.white_rms
            figures = (
                f"white noise {white:.3g} rad/s rms per interval, "
                f"{white / math.sqrt(average.periods):.3g} in the average; the fixed line "
                f"pattern {by_order[0]['pattern_rad_per_s']:.3g} rad/s at order "
                f"{abnormal_order:g}"
            )
        else:
            figures = (
                f"noise {noise:.3g} rad/s rms per interval, {average_noise:.3g} rad/s in the "
                "average"
            )
        reason = (
            f"too noisy: the period average of {average.periods:.3g} excitation periods shows "
            f"the abnormal order {abnormal_order:g} at SNR {snr[0]:.2f} and the meshing order "
            f"{mesh_order:g} at SNR {snr[1]:.2f} (both below {MIN_SNR:g}; {figures}): "
            + (
                "a longer or cleaner recording is needed"
                if not by_order
                else _remedy(data, by_order, amplitudes)
            )
        )
    return RecordingQuality(
        data.size,
        data.revolutions,
        average.periods,
        lines,
        mean_speed,
        noise,
        method,
        average_noise,
        abnormal_order,
        mesh_order,
        amplitudes[0],
        amplitudes[1],
        snr[0],
        snr[1],
        ok,
        reason,
        by_order,
        by_order[0]["limit"] if by_order else "",
    )


def _noise_at(noise: NoiseByKind, order: float) -> dict:
    white, pattern = noise.white_amplitude, noise.pattern_near(order)
    return {
        "order": float(order),
        "white_rad_per_s": white,
        "pattern_rad_per_s": pattern,
        "limit": "fixed pattern" if pattern > white else "white noise",
    }


def _remedy(data: MeasuredIAS, by_order, amplitudes) -> str:
    """What limits and what would help, in words.

    Only the white part of the noise at an order falls with the record's length, the fixed
    pattern stays. A line measured at least twice the white noise's amplitude has a size
    ``sqrt(A^2 - white^2)`` (the noise adds in quadrature), and the length that brings it
    to SNR 4 (the measured SNR scatters by about one around its expectation, so 4 clears 3) is
    ``R white^2 / ((A/4)^2 - pattern^2)``. Weaker lines than that cannot be sized from the
    recording: no length can be named.
    """
    target = MIN_SNR + 1.0
    needed, at_least, measurable = [], [], False
    for at, amplitude in zip(by_order, amplitudes, strict=True):
        white, pattern = at["white_rad_per_s"], at["pattern_rad_per_s"]
        if not (math.isfinite(amplitude) and white > 0):
            continue
        if amplitude > 2.0 * white:
            measurable = True
            room = (amplitude**2 - white**2) / target**2 - pattern**2
            if room > 0:
                needed.append((data.revolutions * white**2 / room, at))
        # a line within the noise is at most its amplitude plus twice the noise's
        room = ((amplitude + 2.0 * white) / target) ** 2 - pattern**2
        if room > 0:
            at_least.append(data.revolutions * white**2 / room)
    at = by_order[0]
    white, pattern = at["white_rad_per_s"], at["pattern_rad_per_s"]
    q = data.noise.quantization_rms if data.noise is not None else None
    counter = ""
    if q is not None and q > 0.5 * data.noise.white_rms:
        counter = (
            f"; the counter's quantization is {q / data.noise.white_rms:.0%} of the white "
            "noise: a faster counter clock lowers it"
        )
    if not measurable:
        kind = "white timing noise" if white >= pattern else "the encoder's fixed line pattern"
        least = (
            f"at least {min(at_least):.3g} carrier revolutions, and more if the lines are weaker"
            if at_least
            else "a calibrated encoder"
        )
        return (
            f"neither order stands out of the noise, where {kind} limits (white {white:.3g} "
            f"rad/s, fixed pattern {pattern:.3g} at order {at['order']:g}): the lines' size "
            "cannot be measured from this recording, so no record length can be named; it "
            f"would take {least}{counter}"
        )
    if not needed:
        return (
            f"at order {at['order']:g} the encoder's fixed line pattern ({pattern:.3g} rad/s, "
            f"white noise {white:.3g}) limits, and no record length lowers it below SNR "
            f"{MIN_SNR:g}: calibrate the encoder (planetias encoder-calibrate with a no-load or "
            "light-load recording, then --encoder FILE.json)"
        )
    revolutions, at = min(needed, key=lambda item: item[0])
    return (
        f"white timing noise ({at['white_rad_per_s']:.3g} rad/s at order {at['order']:g}, "
        f"fixed pattern {at['pattern_rad_per_s']:.3g}) limits and falls with averaging: about "
        f"{revolutions:.3g} carrier revolutions would bring that order to SNR {target:g} (the "
        f"measured SNR scatters by about 1: {target:g} clears {MIN_SNR:g}){counter}"
    )
