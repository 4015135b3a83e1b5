"""Encoder pulse times to IAS: elapsed-time method, quantization, bad inputs."""

import numpy as np
import pytest

from planetias.diagnostics import ias_from_pulse_times, ias_quantization_bound, quantize_pulse_times

PPR = 2500
W0 = 2 * np.pi * 3.0  # 180 r/min carrier: 900 r/min input through the ratio 5 of Table 1


def pulse_times(n_rev, beta=0.0, order=12.0, ppr=PPR, w0=W0, t0=0.01):
    """Edges of an ideal encoder under speed w(theta) = w0 / (1 + beta cos(order theta)).

    Time as a function of angle is t(theta) = t0 + (theta + beta sin(order theta) / order) / w0,
    exact, so the true mean speed over every line interval is known.
    """
    theta = np.arange(int(n_rev * ppr) + 1) * (2 * np.pi / ppr)
    return t0 + (theta + beta * np.sin(order * theta) / order) / w0, theta


def test_constant_speed():
    times, _ = pulse_times(4)
    ias = ias_from_pulse_times(times, PPR)
    assert ias.speed.size == times.size - 1 and ias.samples_per_rev == PPR
    np.testing.assert_allclose(ias.speed, W0, rtol=1e-9)
    np.testing.assert_allclose(ias.angle[:2], [np.pi / PPR, 3 * np.pi / PPR])
    np.testing.assert_allclose(ias.time, 0.5 * (times[1:] + times[:-1]), rtol=1e-15)


def test_sinusoidal_speed_is_the_interval_mean_placed_at_mid_angle():
    beta, order = 0.01, 12.0
    times, theta = pulse_times(3, beta=beta, order=order)
    ias = ias_from_pulse_times(times, PPR)
    exact_mean = np.diff(theta) / np.diff(times)
    np.testing.assert_allclose(ias.speed, exact_mean, rtol=1e-9)
    # As a sample of w at the mid-angle, the error is second order in the line pitch:
    # ~ beta w0 (pi order / ppr)**2 / 6 = 3e-8 relative here.
    at_mid = W0 / (1 + beta * np.cos(order * ias.angle))
    assert np.max(np.abs(ias.speed / at_mid - 1)) < 2 * beta * (np.pi * order / PPR) ** 2 / 6


def test_counter_ticks_and_the_quantization_bound():
    clock = 20e6  # a slow counter so that the quantization shows
    times, theta = pulse_times(2, beta=0.02)
    ticks = quantize_pulse_times(times, clock)
    assert ticks.dtype == np.int64 and np.all(ticks <= times * clock)
    ias = ias_from_pulse_times(ticks, PPR, clock_hz=clock)
    true_mean = np.diff(theta) / np.diff(times)
    error = np.abs(ias.speed / true_mean - 1)
    bound = ias_quantization_bound(true_mean, PPR, clock)
    assert np.all(error <= bound)
    assert error.max() > 0.3 * bound.max()  # the bound is not vacuous
    assert ias_quantization_bound(W0, PPR, clock) == pytest.approx(
        (1 / clock) / (2 * np.pi / (PPR * W0) - 1 / clock)
    )


def test_line_increments_shift_the_angles():
    times, _ = pulse_times(2)
    inc = np.ones(PPR)
    inc[0], inc[1] = 1.5, 0.5
    ias = ias_from_pulse_times(times, PPR, line_increments=inc)
    assert ias.speed[0] == pytest.approx(1.5 * W0) and ias.speed[PPR + 1] == pytest.approx(0.5 * W0)
    assert ias.angle[-1] == pytest.approx(4 * np.pi - np.pi / PPR)


def test_a_million_pulses_give_a_million_intervals():
    """The speed target (10**7 pulses) is measured by benchmarks/diagnostics.py."""
    times = np.arange(10**6) * (2 * np.pi / PPR / W0)
    ias = ias_from_pulse_times(times, PPR)
    assert ias.speed.size == 10**6 - 1
    np.testing.assert_allclose(ias.speed, W0, rtol=1e-9)


@pytest.mark.parametrize(
    ("times", "kwargs", "message"),
    [
        ([0.0, 0.1, np.nan, 0.3], {}, r"times\[2\]=nan is not finite"),
        ([-0.1, 0.1, 0.2], {}, r"times\[0\]=-0.1 is negative"),
        ([0.0, 0.2, 0.1, 0.3], {}, r"times\[2\]=0.1 is not greater than times\[1\]=0.2"),
        ([0.0, 0.1, 0.1], {}, r"times\[2\]=0.1 is not greater than"),
        ([0.0], {}, "1 pulse"),
        ([[0.0, 1.0]], {}, "must be 1-D"),
        ([0.0, 0.5, 1.0], {"clock_hz": 1e6}, "integer counter ticks"),
        (np.array([0, 5, 3]), {"clock_hz": 1e6}, r"times\[2\]=3 is not greater"),
        (np.array([-5, 5, 8]), {"clock_hz": 1e6}, r"times\[0\]=-5 is negative"),
        ([0.0, 1.0], {"clock_hz": -1.0}, "clock_hz=-1.0"),
        (["a", "b"], {}, "must be real numbers"),
    ],
)
def test_bad_pulse_times(times, kwargs, message):
    with pytest.raises(ValueError, match=message):
        ias_from_pulse_times(times, PPR, **kwargs)


def test_bad_ppr_and_increments():
    with pytest.raises(ValueError, match="ppr=0"):
        ias_from_pulse_times([0.0, 1.0], 0)
    with pytest.raises(ValueError, match=r"ppr=2.5"):
        ias_from_pulse_times([0.0, 1.0], 2.5)
    with pytest.raises(ValueError, match=r"line_increments must have shape \(4,\)"):
        ias_from_pulse_times([0.0, 1.0], 4, line_increments=np.ones(3))
    with pytest.raises(ValueError, match=r"line_increments\[1\]=-1.0"):
        ias_from_pulse_times([0.0, 1.0], 2, line_increments=[1.0, -1.0])


def test_bad_quantization_inputs():
    with pytest.raises(ValueError, match=r"times\[1\]=nan is not finite"):
        quantize_pulse_times([0.0, np.nan], 1e6)
    with pytest.raises(ValueError, match=r"times\[0\]=-1.0 is negative"):
        quantize_pulse_times([-1.0], 1e6)
    with pytest.raises(ValueError, match="overflow"):
        quantize_pulse_times([1e12], 1e9)
    with pytest.raises(ValueError, match=r"speed\[0\]=0.0 must be positive"):
        ias_quantization_bound(0.0, PPR, 1e6)
