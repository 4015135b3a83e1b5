"""check_gear_orders on synthetic signals whose lines are placed by hand (not by the model)."""

import numpy as np
import pytest

from planetias.diagnostics import check_gear_orders

PPR = 2500
REVS = 10


def lines(orders, amplitudes, n=PPR * REVS, seed=0, noise=0.0, pattern=0.0):
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    x = 18.85 + sum(
        a * np.cos(2 * np.pi * o * k / PPR + rng.uniform(0, 6.28))
        for o, a in zip(orders, amplitudes, strict=True)
    )
    x = x + noise * rng.standard_normal(n)
    if pattern:  # a fixed error on each of the PPR lines, repeating every revolution
        x = x + np.tile(pattern * rng.standard_normal(PPR), n // PPR)
    return x


def test_lines_on_the_comb_are_consistent_and_another_comb_is_not():
    comb4 = [84.0, 168.0, 12.0, 80.0, 88.0, 1156.0]  # harmonics of Zr/Zs = 84/21 = 4
    ok = check_gear_orders(lines(comb4, [1e-2, 5e-3, 1e-3, 2e-3, 2e-3, 3e-2]), PPR, 4.0)
    assert ok.consistent is True
    comb = [81.0 / 21 * h for h in (1, 3, 5, 19, 22)]  # another ring and sun: 3.857...
    other = check_gear_orders(lines(comb, [5e-3, 4e-3, 3e-3, 1e-2, 1e-2]), PPR, 4.0)
    assert other.consistent is False
    assert other.strongest_off_comb == pytest.approx(81.0 / 21 * 19, abs=0.1)


def test_an_encoder_line_pattern_at_every_whole_order_does_not_count_against_the_set():
    comb4 = [84.0, 168.0, 252.0]
    x = lines(comb4, [1e-2, 5e-3, 2e-3], pattern=2e-3, noise=1e-3)
    check = check_gear_orders(x, PPR, 4.0)
    assert check.consistent is True
    assert check.whole_order_power > 0.0  # seen, and left out


def test_noise_alone_cannot_tell_and_aliases_of_the_comb_count_on_it():
    quiet = check_gear_orders(lines([], [], noise=1e-3), PPR, 4.0)
    assert quiet.consistent is None
    # 16 x 84 = 1344 orders lies above the Nyquist order 1250 and folds to 1156
    folded = check_gear_orders(lines([2500.0 - 1344.0, 84.0], [3e-2, 1e-2]), PPR, 4.0)
    assert folded.consistent is True


def test_periodic_content_of_another_period_in_the_scatter_is_caught():
    # same mesh comb, but lines at odd multiples of 14 (a sun of 18 teeth: 3 x 84/18): they do
    # not repeat with 625 samples (a quarter turn), the scenario's excitation period
    x = lines([84.0, 168.0, 14.0, 42.0, 70.0], [1e-2, 5e-3, 4e-3, 4e-3, 4e-3])
    assert check_gear_orders(x, PPR, 4.0).consistent is True  # on the whole-order comb...
    assert check_gear_orders(x, PPR, 4.0, lines_per_period=625).consistent is False


def test_a_planet_or_ring_fault_comb_is_the_gear_set_s_when_said_so():
    """A planet tooth's lines at 84/31 harmonics, a ring tooth's at 3k (above the encoder
    pattern's level): another comb unless given as the set's fault orders, in the record and
    in its scatter about the quarter-turn period; another sun's comb stays refused."""
    mesh = [84.0, 168.0, 1156.0]
    planet = [84 / 31 * k for k in (1, 2, 3, 17, 40)]
    ring = [3.0, 6.0, 9.0, 15.0, 21.0]
    faults = (84 / 31, 3.0)
    for comb in (planet, ring):
        x = lines([*mesh, *comb], [1e-2, 5e-3, 3e-2] + [4e-3] * len(comb))
        assert check_gear_orders(x, PPR, 4.0, lines_per_period=625).consistent is False
        ok = check_gear_orders(x, PPR, 4.0, lines_per_period=625, fault_orders=faults)
        assert ok.consistent is True, ok.reason
    other = lines([*mesh, 14.0, 42.0, 70.0], [1e-2, 5e-3, 3e-2, 4e-3, 4e-3, 4e-3])
    check = check_gear_orders(other, PPR, 4.0, lines_per_period=625, fault_orders=faults)
    assert check.consistent is False


def test_a_fault_harmonic_beyond_the_sampling_order_counts_where_the_line_average_keeps_it():
    """A ring tooth's harmonics near 1.5 PPR (3k at 3,723 to 3,747 orders: the line average
    keeps 0.21 of them) fold to 1,223-1,247 (2 mod 3, off the direct and from-below combs),
    as a realistic ring fault beside a sun offset put them (docs/validation.md 10.7); lines
    at 14 and 17 orders would fold from 2,514 and 2,517 (under 0.01 kept): off the ring's
    comb."""
    mesh = [84.0, 168.0, 1156.0]
    folded = [3.0 * k - PPR for k in (1241, 1243, 1245, 1247, 1249)]
    x = lines([*mesh, *folded], [1e-2, 5e-3, 3e-2] + [4e-3] * len(folded))
    assert check_gear_orders(x, PPR, 4.0, lines_per_period=625).consistent is False
    ok = check_gear_orders(x, PPR, 4.0, lines_per_period=625, fault_orders=(3.0,))
    assert ok.consistent is True, ok.reason
    near = lines([*mesh, 14.0, 17.0], [1e-2, 5e-3, 3e-2, 4e-3, 4e-3])
    check = check_gear_orders(near, PPR, 4.0, lines_per_period=625, fault_orders=(3.0,))
    assert check.consistent is False


def test_bad_input_is_refused_with_the_value():
    with pytest.raises(ValueError, match="family_order"):
        check_gear_orders(np.ones(10000), PPR, -4.0)
    with pytest.raises(ValueError, match="too short"):
        check_gear_orders(np.ones(100), PPR, 4.0)
    with pytest.raises(ValueError, match="not finite"):
        check_gear_orders(np.full(25000, np.nan), PPR, 4.0)
