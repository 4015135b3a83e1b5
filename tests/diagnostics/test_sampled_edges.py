"""Edges from sampled encoder channels: accuracy at the sampling floor, hysteresis, quadrature."""

from __future__ import annotations

import numpy as np
import pytest

from planetias.diagnostics.encoder_signals import encoder_channels
from planetias.diagnostics.sampled_edges import (
    quadrature_edges,
    rising_edges,
    threshold_crossings,
)

PPR = 2500
FS = 2e6  # [Hz]: 267 samples a line at the paper's carrier speed
T_S = 1 / FS
CARRIER_REV_PER_S = 3.0  # 900 r/min input / (1 + Zr/Zs = 5)


def edge_times(revolutions: float = 2.0, rev_per_s: float = CARRIER_REV_PER_S, jitter=True):
    """Rising edges [s] of a carrier with a 1 % speed ripple at order 12; with ``jitter`` the
    sub-sample position of each edge is drawn at random (so that quantization is uniform;
    a sine channel wants a smooth motion instead, its speed not commensurate with ``FS``)."""
    n = int(revolutions * PPR) + 1
    theta = np.arange(n) * 2 * np.pi / PPR
    t = 1e-4 + (theta + 0.01 * np.sin(12 * theta) / 12) / (2 * np.pi * rev_per_s)
    if jitter:
        t += np.random.default_rng(0).uniform(0, T_S, n) * 0.999
    return t


def test_sharp_ttl_is_timed_at_the_quantization_floor():
    edges = edge_times()
    channels, t0 = encoder_channels(edges, PPR, FS, kind="ttl", noise=0.01, seed=1)
    found = t0 + rising_edges(channels[0], FS)
    assert found.size == edges.size
    rms = np.sqrt(np.mean((found - edges) ** 2))
    bound = 1.1 * T_S / np.sqrt(12)  # issue 15; measured 1.00 T_s/sqrt(12)
    assert rms <= bound, rms / (T_S / np.sqrt(12))


def test_sine_channel_with_one_percent_noise_within_a_twentieth_of_a_sample():
    # noise: 1 % of the 0.5 V amplitude of the 1 Vpp sine (5 mV rms)
    edges = edge_times(rev_per_s=3.1234, jitter=False)
    channels, t0 = encoder_channels(edges, PPR, FS, kind="sine", noise=0.01, seed=2)
    found = t0 + rising_edges(channels[0], FS)
    assert found.size == edges.size
    rms = np.sqrt(np.mean((found - edges) ** 2))
    assert rms <= T_S / 20, rms / T_S  # issue 15; measured 0.036 T_s


def test_slow_ttl_ramp_is_fitted_better_than_the_floor():
    edges = edge_times(revolutions=1)
    # a 10-sample ramp: the cubic fit over the ramp, not the straddling pair
    channels, t0 = encoder_channels(edges, PPR, FS, kind="ttl", rise_time=10 * T_S, noise=0.01)
    found = t0 + rising_edges(channels[0], FS)
    rms = np.sqrt(np.mean((found - edges) ** 2))
    assert rms < 0.1 * T_S, rms / T_S


def test_hysteresis_rejects_noise_that_a_bare_threshold_counts():
    rng = np.random.default_rng(3)
    n = 4000
    x = np.where((np.arange(n) // 500) % 2 == 1, 1.0, 0.0)
    x[1000:1500] = 0.5 + 0.05 * rng.standard_normal(500)  # a noisy plateau on the threshold
    narrow = rising_edges(x, FS, threshold=0.5, hysteresis=1e-6)
    wide = rising_edges(x, FS, threshold=0.5, hysteresis=0.6)
    assert narrow.size > 10
    # the plateau starts from low and ends at low: only the clean rises at 500, 2500, 3500
    np.testing.assert_allclose(wide * FS, [499.5, 2499.5, 3499.5])


def test_falling_both_and_axis():
    x = np.tile(np.r_[np.zeros(10), np.ones(10)], 5)
    rise = rising_edges(x, 1.0)
    fall = threshold_crossings(x, 1.0, direction="falling")
    both, up = threshold_crossings(x, 1.0, direction="both")
    np.testing.assert_allclose(rise, 9.5 + 20 * np.arange(5))
    np.testing.assert_allclose(fall, 19.5 + 20 * np.arange(4))
    np.testing.assert_allclose(both, np.sort(np.r_[rise, fall]))
    assert up.sum() == 5
    two = threshold_crossings(np.stack([x, 1 - x], axis=1), 1.0, axis=0)
    np.testing.assert_allclose(two[0], rise)
    np.testing.assert_allclose(two[1], fall)


def test_quadrature_counts_with_direction_and_index_fixes_the_line():
    edges = edge_times(revolutions=2.2)
    channels, t0 = encoder_channels(edges, PPR, FS, kind="ttl", noise=0.01, index_line=700)
    q = quadrature_edges(*channels[:2], FS, index=channels[2], ppr=PPR)
    assert q.monotonic and q.times.size == edges.size
    assert q.count[-1] == edges.size and (q.direction == 1).all()
    assert q.first_line == (-700) % PPR  # edge 700 is the index line
    assert q.index_times.size == 2  # at edges 700 and 3200 of 5501
    np.testing.assert_allclose(q.index_times + t0, edges[[700, 3200]] - 0.25 / (PPR * 3), atol=4e-6)
    # backwards: the same channels reversed in time count down
    flat = quadrature_edges(*channels[:2], FS, index=np.zeros_like(channels[2]), ppr=PPR)
    assert flat.index_times.size == 0 and flat.first_line is None  # shorter than a turn
    back = quadrature_edges(channels[0][::-1], channels[1][::-1], FS)
    assert (back.direction == -1).all() and back.count[-1] == -edges.size


def test_reversal_is_seen():
    a = np.tile(np.r_[np.zeros(8), np.ones(8)], 6)
    b = np.roll(a, 4)  # B lags A by a quarter line: forwards
    forward = quadrature_edges(a, b, 1.0)
    assert (forward.direction == 1).all()
    # run back through the second half
    a2, b2 = np.r_[a, a[::-1]], np.r_[b, b[::-1]]
    both = quadrature_edges(a2, b2, 1.0)
    assert not both.monotonic and both.count[-1] == 0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"x": np.ones(10), "fs": 1.0}, "the channel is flat"),
        ({"x": np.r_[0.0, np.nan, 1.0], "fs": 1.0}, r"x\[1\]=nan is not finite"),
        ({"x": np.r_[0.0, 1.0], "fs": 0.0}, "fs=0.0 must be a positive"),
        ({"x": np.r_[0.0, 1.0], "fs": 1.0, "direction": "up"}, "direction='up' is not one of"),
        ({"x": np.r_[0.0, 1.0], "fs": 1.0, "shape": "square"}, "shape='square' is not one of"),
        ({"x": np.r_[0.0, 1.0], "fs": 1.0, "hysteresis": -1}, "hysteresis=-1"),
    ],
)
def test_bad_input_echoes_the_value(kwargs, message):
    with pytest.raises(ValueError, match=message):
        threshold_crossings(**kwargs)
