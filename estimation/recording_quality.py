"""What a recording offers for identification: its length, noise and order lines, and the
figures behind a refusal (:func:`assess_recording`, :class:`RecordingQuality`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetias.diagnostics import NoiseByKind

from .data import MeasuredIAS, period_scatter_noise

__all__ = [
    "MIN_SNR",
    "RecordingError",
    "RecordingMismatchError",
    "RecordingQuality",
    "assess_recording",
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
