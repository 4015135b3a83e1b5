"""Diagnostics speed on 10**7 samples, as ratios against an FFT baseline measured in the same run.

Measured, each as the best of a few interleaved repetitions:

* ``fft``: one ``numpy.fft.rfft`` plus one ``numpy.fft.irfft`` of a 10**7-sample signal (the
  baseline);
* ``chain``: :func:`planetias.diagnostics.analyze_abnormal` on the same signal: order spectrum,
  envelope spectrum, abnormal-preserving reconstruction, kurtosis of the raw and reconstructed
  signal, SER at the first three meshing harmonics (target: at most 3x the baseline);
* ``separate``: the same five results from the five public functions called one after the other
  (each takes its own transforms), for comparison;
* ``pulses_to_ias``: 10**7 encoder rising-edge times to IAS (target: under 1 s);
* ``pulse_report``: :func:`planetias.diagnostics.check_pulse_train` on the same 10**7 pulses;
* ``ttl_to_edges`` and ``sine_to_edges``: 10**7 samples of an encoder's A channel sampled at
  2 MHz (3 carrier rev/s, 267 samples a line, 1 % noise), a sharp TTL and a 1 Vpp sine, to
  rising-edge times (:func:`planetias.diagnostics.sampled_edges.rising_edges`; target: under
  1 s each), with the rms error of the edges found in sample periods.

Run: ``python benchmarks/diagnostics.py`` (about half a minute on two cores). The last line holds
key=value pairs for CI.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from planetias.diagnostics import (
    analyze_abnormal,
    check_pulse_train,
    envelope_order_spectrum,
    ias_from_pulse_times,
    order_spectrum,
    pearson_kurtosis,
    reconstruct_abnormal,
    sideband_energy_ratio,
)
from planetias.diagnostics.encoder_signals import encoder_channels
from planetias.diagnostics.sampled_edges import rising_edges

N = 10**7
SPR = 2500  # samples (encoder lines) per carrier revolution
ABNORMAL, MESH = 12.0, 84.0  # Table 2
REPEATS = 3


def ias_signal(n: int) -> np.ndarray:
    """IAS-like record [rad/s]: mean speed, meshing harmonics, a fault dip per abnormal period."""
    rng = np.random.default_rng(0)
    theta = np.arange(n) / SPR
    phase = (theta * ABNORMAL) % 1.0
    return (
        18.85
        + 0.01 * np.cos(2 * np.pi * MESH * theta)
        + 0.003 * np.cos(2 * np.pi * 2 * MESH * theta + 1.0)
        - 0.002 * np.exp(-0.5 * ((phase - 0.3) / 0.01) ** 2)
        + 1e-4 * rng.standard_normal(n)
    )


def pulse_times(n: int) -> np.ndarray:
    """Rising edges [s] of a 2500-line encoder at 3 rev/s with a 1 % ripple at order 12."""
    theta = np.arange(n) * (2 * np.pi / SPR)
    return (theta + 0.01 * np.sin(ABNORMAL * theta) / ABNORMAL) / (2 * np.pi * 3.0)


FS = 2e6  # [Hz] the DAQ's sample rate


def sampled_channel(kind: str, n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """``n`` samples of the A channel at FS (3.1 rev/s with a 1 % ripple at order 12, 1 %
    noise), its true edges [s] and the time of its first sample [s]."""
    lines = int(n / (FS / (3.1 * SPR))) + 2
    theta = np.arange(lines) * (2 * np.pi / SPR)
    edges = 1e-4 + (theta + 0.01 * np.sin(ABNORMAL * theta) / ABNORMAL) / (2 * np.pi * 3.1)
    channels, start = encoder_channels(edges, SPR, FS, kind=kind, noise=0.01, seed=1)
    return channels[0, :n].copy(), edges, start


def edge_rms(found: np.ndarray, edges: np.ndarray, start: float) -> float:
    """RMS error of the edges found [sample periods]."""
    return float(np.sqrt(np.mean((start + found - edges[: found.size]) ** 2)) * FS)


def baseline(x: np.ndarray) -> None:
    np.fft.irfft(np.fft.rfft(x), n=x.size)


def chain(x: np.ndarray) -> None:
    analyze_abnormal(x, SPR, ABNORMAL, MESH, workers=2)


def separate(x: np.ndarray) -> None:
    order_spectrum(x, SPR)
    envelope_order_spectrum(x, SPR)
    recon = reconstruct_abnormal(x, SPR, ABNORMAL, MESH)
    pearson_kurtosis(x)
    pearson_kurtosis(recon.signal)
    sideband_energy_ratio(x, SPR, MESH, ABNORMAL)


def timed(fn, *args) -> float:
    start = time.perf_counter()
    fn(*args)
    return time.perf_counter() - start


def main() -> int:
    x = ias_signal(N)
    times = pulse_times(N)
    ttl, ttl_edges, ttl_start = sampled_channel("ttl", N)
    sine, sine_edges, sine_start = sampled_channel("sine", N)
    best: dict[str, float] = {}
    plan = [
        ("fft", baseline, x, REPEATS),
        ("chain", chain, x, REPEATS),
        ("separate", separate, x, 2),
        ("pulses_to_ias", lambda t: ias_from_pulse_times(t, SPR), times, REPEATS),
        ("pulse_report", lambda t: check_pulse_train(t, SPR), times, 1),
        ("ttl_to_edges", lambda a: rising_edges(a, FS), ttl, REPEATS),
        ("sine_to_edges", lambda a: rising_edges(a, FS), sine, REPEATS),
    ]
    for round_ in range(REPEATS):
        for name, fn, arg, repeats in plan:
            if round_ < repeats:
                best[name] = min(best.get(name, np.inf), timed(fn, arg))

    fft = best["fft"]
    rows = [
        ("numpy rfft + irfft, 1e7 samples (baseline)", best["fft"], 1.0, ""),
        ("chain: analyze_abnormal, 1e7 samples", best["chain"], best["chain"] / fft, "<= 3x"),
        ("five public functions one by one", best["separate"], best["separate"] / fft, ""),
        ("1e7 pulses -> IAS", best["pulses_to_ias"], np.nan, "< 1 s"),
        ("1e7 pulses -> quality report", best["pulse_report"], np.nan, ""),
        ("1e7 samples, sharp TTL -> edges", best["ttl_to_edges"], np.nan, "<= 1 s"),
        ("1e7 samples, 1 Vpp sine -> edges", best["sine_to_edges"], np.nan, "<= 1 s"),
    ]
    ttl_rms = edge_rms(rising_edges(ttl, FS), ttl_edges, ttl_start)
    sine_rms = edge_rms(rising_edges(sine, FS), sine_edges, sine_start)
    print(f"{'measurement':<46} {'seconds':>8} {'x fft':>7}  target")
    for label, seconds, ratio, target in rows:
        ratio_text = f"{ratio:7.2f}" if np.isfinite(ratio) else f"{'':7}"
        print(f"{label:<46} {seconds:8.3f} {ratio_text}  {target}")
    print(
        f"fft_baseline_s={fft:.3f} chain_s={best['chain']:.3f} "
        f"chain_over_fft={best['chain'] / fft:.2f} "
        f"separate_over_fft={best['separate'] / fft:.2f} "
        f"pulses_to_ias_s={best['pulses_to_ias']:.3f} "
        f"pulse_report_s={best['pulse_report']:.3f} "
        f"ttl_to_edges_s={best['ttl_to_edges']:.3f} sine_to_edges_s={best['sine_to_edges']:.3f} "
        f"ttl_edge_rms_over_floor={ttl_rms * np.sqrt(12):.3f} sine_edge_rms_Ts={sine_rms:.4f}"
    )
    print(
        f"edge rms: sharp TTL {ttl_rms:.4f} T_s = {ttl_rms * np.sqrt(12):.3f} T_s/sqrt(12) "
        f"(target <= 1.1); sine {sine_rms:.4f} T_s (target <= 0.05)"
    )
    ok = (
        best["chain"] <= 3 * fft
        and best["pulses_to_ias"] < 1.0
        and best["ttl_to_edges"] <= 1.0
        and best["sine_to_edges"] <= 1.0
        and ttl_rms * np.sqrt(12) <= 1.1
        and sine_rms <= 0.05
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
