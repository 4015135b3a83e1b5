"""Noise by kind: white noise falls with averaging, the fixed line pattern does not."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetias.diagnostics import add_encoder_artefacts, quantize_pulse_times
from planetias.diagnostics.noise_by_kind import noise_by_kind

PPR = 2500
SPEED = 900 * 2 * math.pi / 60 / 5  # [rad/s] the paper's carrier
STEP = 2 * math.pi / PPR


def train(revolutions: int, **artefacts) -> np.ndarray:
    t = 1e-3 + np.arange(revolutions * PPR + 1) * STEP / SPEED
    return add_encoder_artefacts(t, PPR, **artefacts)


def test_white_jitter_and_quantization_are_white_and_fall_with_averaging():
    jitter, clock = 5e-9, 80e6
    interval = STEP / SPEED
    # an interval is off by the difference of two jitters and of two floored ticks
    expected = SPEED * math.sqrt(2 * jitter**2 + (1 / clock) ** 2 / 6) / interval
    results = {}
    for revolutions in (4, 16):
        ticks = quantize_pulse_times(train(revolutions, timing_jitter_s=jitter, seed=1), clock)
        results[revolutions] = noise_by_kind(ticks, PPR, clock_hz=clock)
    for r in results.values():
        assert r.white_rms == pytest.approx(expected, rel=0.03)
        # nothing fixed in angle: what is left after the white share is taken out is the
        # scatter of that share's estimate over 2500 lines, sqrt(sqrt(2 / 2500)) = 0.17 of it
        # at one standard deviation; 0.3 is three
        assert r.pattern_rms < 0.3 * r.white_rms_averaged
    ratio = results[4].white_rms_averaged / results[16].white_rms_averaged
    assert ratio == pytest.approx(2.0, rel=0.05)
    assert results[4].quantization_rms == pytest.approx(
        SPEED * (1 / clock) / math.sqrt(6) / interval
    )


def test_line_pattern_is_fixed_and_does_not_fall_with_averaging():
    rms_rad = 20e-6
    clean = train(8)
    lined = train(8, line_error_rms_rad=rms_rad, line_pattern_seed=3)
    offsets = (lined - clean)[:PPR] * SPEED  # [rad] each line's angular offset
    # the IAS error of interval j is -speed (offset[j+1] - offset[j]) / step
    expected = SPEED * np.sqrt(np.mean((np.roll(offsets, -1) - offsets) ** 2)) / STEP
    short = noise_by_kind(lined[: 3 * PPR + 1], PPR)
    long = noise_by_kind(lined, PPR)
    for r in (short, long):
        assert r.pattern_rms == pytest.approx(expected, rel=0.01)
        assert r.white_rms < 1e-3 * r.pattern_rms
    limits = long.at_order(12.0)
    assert limits["limit"] == "fixed pattern"
    assert long.at_order(12.5)["pattern_rad_per_s"] == 0.0  # not an integer order


def test_protected_gear_orders_and_drift():
    theta = np.arange(6 * PPR + 1) * STEP
    drift = 0.02  # the speed rises by 2 % over the record
    speed = SPEED * (1 + drift * theta / theta[-1]) * (1 + 1e-3 * np.cos(12 * theta))
    t = 1e-3 + np.concatenate([[0.0], np.cumsum(STEP / (0.5 * (speed[1:] + speed[:-1])))])
    kept = noise_by_kind(t, PPR)
    protected = noise_by_kind(t, PPR, protect_orders=[12])
    assert kept.pattern_spectrum[12] == pytest.approx(1e-3 * SPEED, rel=0.05)
    assert protected.pattern_spectrum[12] == 0.0
    assert protected.pattern_rms < 0.05 * kept.pattern_rms
    assert kept.drift_percent == pytest.approx(100 * drift * 5 / 6, rel=0.05)


def test_needs_two_revolutions():
    with pytest.raises(ValueError, match="needs two whole revolutions"):
        noise_by_kind(train(1), PPR)
