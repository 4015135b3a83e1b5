"""Abnormal-preserving spectral component reconstruction (paper Eqs. 18-20)."""

import numpy as np
import pytest

from planetias.diagnostics import (
    abnormal_order_sequence,
    pearson_kurtosis,
    reconstruct_abnormal,
)

SPR = 2500
O_AS, O_M = 12.0, 84.0  # Table 2
O_AS_19 = 3 * 84 / 19  # Zr = 84, Zs = 19, three planets: off-bin on most records


def angle(n_rev):
    return np.arange(int(n_rev * SPR)) / SPR


def mesh(theta):
    return np.cos(2 * np.pi * O_M * theta) + 0.4 * np.cos(2 * np.pi * 2 * O_M * theta + 0.5)


def abnormal_lines(theta, order, n_harmonics=40, skip_every=None):
    """Sum of harmonics k*order with amplitudes 0.02/k; ``skip_every`` drops mesh coincidences."""
    ks = [k for k in range(1, n_harmonics + 1) if skip_every is None or k % skip_every]
    return sum(0.02 / k * np.cos(2 * np.pi * k * order * theta + 0.3 * k) for k in ks)


def literal_eqs_18_20(x, keep_orders, spr):
    """Eqs. 18-20 as printed: full complex FFT, 0/1 mask at +/- f_k, inverse FFT."""
    n = x.size
    spectrum = np.fft.fft(x)
    mask = np.zeros(n)
    bins = np.rint(np.asarray(keep_orders) * n / spr).astype(int)
    mask[bins] = 1
    mask[(-bins) % n] = 1
    return np.fft.ifft(spectrum * mask).real


def test_order_sequence_for_table_2_excludes_every_seventh_harmonic():
    kept, excluded = abnormal_order_sequence(O_AS, O_M, 200)
    np.testing.assert_allclose(excluded, [84, 168])
    np.testing.assert_allclose(kept, [12 * k for k in range(1, 17) if k % 7])


def test_order_sequence_when_zs_does_not_divide_zr():
    kept, excluded = abnormal_order_sequence(O_AS_19, O_M, 600)
    np.testing.assert_allclose(excluded, [252, 504])  # k = 19, 38 meet 3*84, 6*84
    assert kept.size == int(600 // O_AS_19) - 2


def test_matches_the_literal_equations_on_bin():
    theta = angle(5)
    rng = np.random.default_rng(4)
    x = mesh(theta) + abnormal_lines(theta, O_AS) + 0.01 * rng.standard_normal(theta.size)
    result = reconstruct_abnormal(x, SPR, O_AS, O_M)
    assert result.method == "bins" and result.n_used == x.size
    np.testing.assert_allclose(
        result.signal, literal_eqs_18_20(x, result.orders, SPR), rtol=0, atol=1e-13
    )
    assert result.period is not None and x.size % result.period == 0


def test_recovers_the_abnormal_component_on_bin():
    theta = angle(5)
    x = 18.85 + mesh(theta) + abnormal_lines(theta, O_AS)
    expected = abnormal_lines(theta, O_AS, skip_every=7)
    result = reconstruct_abnormal(x, SPR, O_AS, O_M)
    np.testing.assert_allclose(result.signal, expected, rtol=0, atol=1e-12)


def fault_and_eccentricity(theta):
    """Same meshing; a localized fault (one narrow dip per abnormal period) or an eccentricity
    (mesh amplitude modulated once per abnormal period, plus the same order in the speed)."""
    phase = (theta * O_AS) % 1.0
    fault = mesh(theta) - 0.3 * np.exp(-0.5 * ((phase - 0.5) / 0.004) ** 2)
    modulation = 1 + 0.1 * np.cos(2 * np.pi * O_AS * theta)
    eccentric = modulation * mesh(theta) + 0.02 * np.cos(2 * np.pi * O_AS * theta)
    return fault, eccentric


def test_reconstruction_separates_fault_from_eccentricity_by_kurtosis():
    """The paper's Table 3 pattern: the raw kurtosis does not tell them apart, the
    reconstruction's does (jitters for the fault, a smooth modulation for the eccentricity)."""
    fault, eccentric = fault_and_eccentricity(angle(5))
    assert pearson_kurtosis(fault) < 3 and pearson_kurtosis(eccentric) < 3
    k_fault = pearson_kurtosis(reconstruct_abnormal(fault, SPR, O_AS, O_M).signal)
    k_eccentric = pearson_kurtosis(reconstruct_abnormal(eccentric, SPR, O_AS, O_M).signal)
    assert k_fault > 8
    assert k_eccentric < 4 and k_fault > 2 * k_eccentric


def test_sinusoidal_modulation_keeps_the_kurtosis_of_a_sine():
    """A smooth once-per-abnormal-period speed modulation reconstructs to that sine."""
    theta = angle(5)
    x = mesh(theta) + 0.05 * np.cos(2 * np.pi * O_AS * theta + 1.0)
    result = reconstruct_abnormal(x, SPR, O_AS, O_M)
    assert pearson_kurtosis(result.signal) == pytest.approx(1.5, abs=1e-9)


@pytest.mark.parametrize(
    ("n_rev", "method", "expected_method"),
    [(20, "auto", "trim"), (20, "trim", "trim"), (20, "fit", "fit"), (5, "auto", "fit"),
     (1, "auto", "fit")],
)  # fmt: skip
def test_off_bin_abnormal_order_is_recovered(n_rev, method, expected_method):
    """Zs = 19 does not divide Zr = 84: O_as = 252/19 is off-bin on records not a multiple of 19
    carrier revolutions. Tolerance 1e-9 absolute on a 0.02-amplitude component (no noise)."""
    theta = angle(n_rev)
    x = 18.85 + mesh(theta) + abnormal_lines(theta, O_AS_19)
    expected = abnormal_lines(theta, O_AS_19, skip_every=19)
    result = reconstruct_abnormal(x, SPR, O_AS_19, O_M, method=method, max_order=600)
    assert result.method == expected_method
    if expected_method == "trim":
        assert result.n_used == 19 * SPR
    np.testing.assert_allclose(result.signal, expected, rtol=0, atol=1e-9)


def test_off_bin_with_noise_stays_within_the_noise_level():
    rng = np.random.default_rng(5)
    theta = angle(5)
    clean = abnormal_lines(theta, O_AS_19, skip_every=19)
    x = mesh(theta) + abnormal_lines(theta, O_AS_19) + 0.01 * rng.standard_normal(theta.size)
    result = reconstruct_abnormal(x, SPR, O_AS_19, O_M, max_order=600)
    # 43 fitted sinusoids from 12500 samples of sigma 0.01: rms error ~ 0.01*sqrt(86/12500)
    assert np.sqrt(np.mean((result.signal - clean) ** 2)) < 3 * 0.01 * np.sqrt(86 / 12500)


def test_naive_bins_on_an_off_bin_record_would_be_wrong():
    theta = angle(5)
    x = mesh(theta) + abnormal_lines(theta, O_AS_19)
    with pytest.raises(ValueError, match=r"method='bins' needs every order on a bin"):
        reconstruct_abnormal(x, SPR, O_AS_19, O_M, method="bins")
    with pytest.raises(ValueError, match="method='trim'"):
        reconstruct_abnormal(x, SPR, O_AS_19, O_M, method="trim")


def test_batch_along_axis_0():
    theta = angle(5)
    a = mesh(theta) + abnormal_lines(theta, O_AS)
    b = 2 * a
    single = reconstruct_abnormal(a, SPR, O_AS, O_M).signal
    batch = reconstruct_abnormal(np.stack([a, b], axis=1), SPR, O_AS, O_M, axis=0).signal
    np.testing.assert_allclose(batch[:, 0], single, atol=1e-13)
    np.testing.assert_allclose(batch[:, 1], 2 * single, atol=1e-13)


def test_nothing_to_keep_gives_zeros():
    x = np.ones(SPR)
    result = reconstruct_abnormal(x, SPR, 84.0, 84.0)
    assert result.orders.size == 0 or np.all(result.signal == 0)
    result = reconstruct_abnormal(x, SPR, 12.0, 84.0, max_order=10)
    assert result.orders.size == 0 and np.all(result.signal == 0)


def test_bad_arguments():
    x = np.zeros(SPR)
    with pytest.raises(ValueError, match="method='exact' is not one of"):
        reconstruct_abnormal(x, SPR, O_AS, O_M, method="exact")
    with pytest.raises(ValueError, match=r"abnormal_order=0.0"):
        reconstruct_abnormal(x, SPR, 0, O_M)
    with pytest.raises(ValueError, match=r"mesh_atol=-1.0"):
        reconstruct_abnormal(x, SPR, O_AS, O_M, mesh_atol=-1)
    with pytest.raises(ValueError, match=r"max_order=0.0"):
        reconstruct_abnormal(x, SPR, O_AS, O_M, max_order=0)


def test_the_orders_in_the_order_of_another_signature_are_refused_not_zeros():
    """Passed as (x, O_as, O_m, spr) (this function's order until December 2026) the call
    returned zeros: now samples_per_rev = 12 puts the abnormal order above Nyquist."""
    x = np.random.default_rng(0).normal(size=SPR)
    with pytest.raises(ValueError, match="Nyquist order 6 of samples_per_rev=12"):
        reconstruct_abnormal(x, O_AS, O_M, SPR)
