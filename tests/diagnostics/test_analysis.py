"""The shared-transform chain equals the separate public functions."""

import subprocess
import sys

import numpy as np
import pytest

from planetias.diagnostics import (
    analyze_abnormal,
    envelope_order_spectrum,
    order_spectrum,
    pearson_kurtosis,
    reconstruct_abnormal,
    sideband_energy_ratio,
)

SPR = 2500


def ias(n_rev, abnormal_order, seed=15):
    rng = np.random.default_rng(seed)
    theta = np.arange(n_rev * SPR) / SPR
    phase = (theta * abnormal_order) % 1.0
    return (
        18.85
        + 0.01 * np.cos(2 * np.pi * 84 * theta)
        + 0.003 * np.cos(2 * np.pi * 168 * theta + 1)
        - 0.002 * np.exp(-0.5 * ((phase - 0.3) / 0.01) ** 2)
        + 1e-4 * rng.standard_normal(theta.size)
    )


@pytest.mark.parametrize("workers", [1, 2])
def test_chain_equals_separate_calls_on_bin(workers):
    x = ias(5, 12.0)
    chain = analyze_abnormal(x, SPR, 12.0, 84.0, workers=workers)
    np.testing.assert_allclose(
        chain.spectrum.amplitude, order_spectrum(x, SPR).amplitude, rtol=0, atol=1e-15
    )
    np.testing.assert_allclose(
        chain.envelope_spectrum.amplitude,
        envelope_order_spectrum(x, SPR).amplitude,
        rtol=0,
        atol=1e-15,
    )
    recon = reconstruct_abnormal(x, SPR, 12.0, 84.0)
    np.testing.assert_allclose(chain.reconstruction.signal, recon.signal, rtol=0, atol=1e-13)
    assert chain.kurtosis_raw == pytest.approx(pearson_kurtosis(x), rel=1e-12)
    assert chain.kurtosis_reconstructed == pytest.approx(pearson_kurtosis(recon.signal), rel=1e-12)
    assert chain.kurtosis_reconstructed > 5
    np.testing.assert_allclose(
        chain.ser.values, sideband_energy_ratio(x, SPR, 84.0, 12.0).values, rtol=1e-10
    )


def test_chain_falls_back_off_bin():
    order = 3 * 84 / 19
    x = ias(5, order)
    chain = analyze_abnormal(x, SPR, order, 84.0)
    assert chain.reconstruction.method == "fit" and chain.ser.method == "fit"
    assert chain.kurtosis_reconstructed > 5


def test_chain_rejects_batches():
    with pytest.raises(ValueError, match="one record"):
        analyze_abnormal(np.zeros((2, SPR)), SPR, 12.0, 84.0)


def test_diagnostics_imports_only_numpy_and_scipy():
    code = (
        "import sys, planetias.diagnostics\n"
        "bad = [m for m in ('casadi', 'matplotlib', 'planetias.model', 'planetias.estimation',"
        " 'planetias.scenarios') if m in sys.modules]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
