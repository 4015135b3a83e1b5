"""The paper's whole signal chain on one IAS record, with the transforms shared.

:func:`analyze_abnormal` returns what Sections 4.2 and 5 compute from one IAS record: the order
spectrum (Fig. 10), the envelope spectrum (Fig. 11), the abnormal-preserving reconstruction
(Fig. 12), the kurtosis of the raw and of the reconstructed signal (Table 3) and the SER at the
meshing harmonics (Table 4). Calling the five public functions one by one gives the same
numbers (tested) but takes each its own rfft; here a single rfft of the record feeds the order
spectrum, the Hilbert transform, the reconstruction and the SER, and independent steps run on
two threads (pocketfft and numpy release the GIL).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import scipy.fft

from ._validation import as_signal, check_positive, check_positive_int
from .envelope import envelope_order_spectrum, hilbert_from_rfft, modulus
from .exact_orders import choose_method
from .indicators import pearson_kurtosis
from .order_spectrum import OrderSpectrum, amplitude_scale, order_spectrum
from .reconstruction import (
    AbnormalReconstruction,
    abnormal_order_sequence,
    periodic_from_lines,
    reconstruct_abnormal,
)
from .sideband import (
    DEFAULT_FLOOR,
    DEFAULT_SIDEBANDS,
    SidebandEnergyRatio,
    _sideband_energy_ratio,
    sideband_energy_ratio,
)


@dataclass(frozen=True)
class AbnormalAnalysis:
    """Everything Sections 4.2 and 5 compute from one IAS record.

    Attributes
    ----------
    spectrum : OrderSpectrum
        Order spectrum of the mean-removed signal (rectangular window).
    envelope_spectrum : OrderSpectrum
        Order spectrum of the Hilbert envelope, its mean removed.
    reconstruction : AbnormalReconstruction
        Abnormal-preserving reconstruction (Eqs. 18-20).
    kurtosis_raw, kurtosis_reconstructed : float
        Pearson kurtosis of the signal and of the reconstruction (Table 3).
    ser : SidebandEnergyRatio
        SER at the requested meshing harmonics (Table 4).
    """

    spectrum: OrderSpectrum
    envelope_spectrum: OrderSpectrum
    reconstruction: AbnormalReconstruction
    kurtosis_raw: float
    kurtosis_reconstructed: float
    ser: SidebandEnergyRatio


def analyze_abnormal(
    x,
    samples_per_rev: float,
    abnormal_order: float,
    mesh_order: float,
    *,
    harmonics=(1, 2, 3),
    n_sidebands: int = DEFAULT_SIDEBANDS,
    max_order: float | None = None,
    mesh_atol: float = 1e-6,
    workers: int = 2,
) -> AbnormalAnalysis:
    """Order and envelope spectra, reconstruction, kurtosis and SER of one IAS record.

    Parameters
    ----------
    x : array_like, shape (n,)
        One record of an equal-angle signal (the carrier IAS [rad/s]).
    samples_per_rev : float
        Samples per revolution [1/rev].
    abnormal_order : float
        ``O_as`` [cycles/rev]; also the SER sideband spacing.
    mesh_order : float
        ``O_m`` [cycles/rev].
    harmonics : sequence of int, optional
        Meshing harmonics for the SER.
    n_sidebands : int, optional
        Sidebands per side for the SER (see
        :func:`~planetias.diagnostics.sideband_energy_ratio`).
    max_order : float, optional
        Highest abnormal harmonic reconstructed [cycles/rev]; default Nyquist.
    mesh_atol : float, optional
        Tolerance [orders] for coincidence with a mesh harmonic.
    workers : int, optional
        Threads for independent steps (default 2); 1 runs everything serially.

    Returns
    -------
    AbnormalAnalysis

    Notes
    -----
    When ``O_as`` or ``O_m`` is off-bin for this record, the spectra are still those of the
    whole record, and the reconstruction and the SER fall back to their own ``"auto"`` methods
    (trim or fit), each with its own transforms.
    """
    samples_per_rev = check_positive("samples_per_rev", samples_per_rev)
    abnormal_order = check_positive("abnormal_order", abnormal_order)
    mesh_order = check_positive("mesh_order", mesh_order)
    workers = check_positive_int("workers", workers)
    x = as_signal(x)
    if x.ndim != 1:
        raise ValueError(f"x must be one record (1-D), got shape {x.shape}")
    n = x.size
    nyquist = samples_per_rev / 2
    method, _ = choose_method("auto", np.array([abnormal_order, mesh_order]), n, samples_per_rev)
    if method != "bins":
        return _separately(
            x,
            samples_per_rev,
            abnormal_order,
            mesh_order,
            harmonics,
            n_sidebands,
            max_order,
            mesh_atol,
        )
    top = nyquist if max_order is None else min(check_positive("max_order", max_order), nyquist)
    kept, excluded = abnormal_order_sequence(abnormal_order, mesh_order, top, mesh_atol=mesh_atol)
    pool = ThreadPoolExecutor(max_workers=workers) if workers > 1 else None

    def run(fn, *args):
        if pool is None:
            return _Done(fn(*args))
        return pool.submit(fn, *args)

    try:
        centred = x - x.mean()
        spectrum = scipy.fft.rfft(centred)
        hilbert = run(hilbert_from_rfft, spectrum, n)
        kurt_raw = run(pearson_kurtosis, x)
        bins = np.rint(kept * (n / samples_per_rev)).astype(np.intp)
        recon = run(_reconstruct_from_spectrum, spectrum, bins, n) if kept.size else None
        scale = amplitude_scale(n, float(n))
        amplitude = run(lambda: np.abs(spectrum) * scale)
        env = modulus(centred, hilbert.result())
        env -= env.mean()
        env_amplitude = run(lambda: np.abs(scipy.fft.rfft(env)) * scale)
        if recon is None:
            signal, period = np.zeros(n), 1
        else:
            signal, period = recon.result()
        # Kurtosis over whole periods equals that of one period of the tiled reconstruction.
        whole = n % period == 0
        kurt_rec = run(pearson_kurtosis, signal[:period] if whole else signal)
        amplitude = amplitude.result()

        def read(orders, _mesh_harmonics):
            return amplitude[np.rint(orders * (n / samples_per_rev)).astype(np.intp)], "bins"

        ser = _sideband_energy_ratio(
            read,
            nyquist,
            mesh_order,
            abnormal_order,
            harmonics,
            n_sidebands,
            mesh_atol,
            DEFAULT_FLOOR,
        )
        orders = scipy.fft.rfftfreq(n, d=1.0 / samples_per_rev)
        return AbnormalAnalysis(
            spectrum=OrderSpectrum(orders, amplitude, "rectangular", samples_per_rev, n),
            envelope_spectrum=OrderSpectrum(
                orders, env_amplitude.result(), "rectangular", samples_per_rev, n
            ),
            reconstruction=AbnormalReconstruction(
                signal=signal,
                orders=kept,
                excluded_orders=excluded,
                method="bins",
                n_used=n,
                period=period,
            ),
            kurtosis_raw=float(kurt_raw.result()),
            kurtosis_reconstructed=float(kurt_rec.result()),
            ser=ser,
        )
    finally:
        if pool is not None:
            pool.shutdown(wait=True)


class _Done:
    """Stand-in for a finished future when running serially."""

    def __init__(self, value):
        self._value = value

    def result(self):
        return self._value


def _reconstruct_from_spectrum(spectrum: np.ndarray, bins: np.ndarray, n: int):
    return periodic_from_lines(spectrum[bins], bins, n, n)


def _separately(
    x, samples_per_rev, abnormal_order, mesh_order, harmonics, n_sidebands, max_order, mesh_atol
) -> AbnormalAnalysis:
    recon = reconstruct_abnormal(
        x, samples_per_rev, abnormal_order, mesh_order, max_order=max_order, mesh_atol=mesh_atol
    )
    return AbnormalAnalysis(
        spectrum=order_spectrum(x, samples_per_rev),
        envelope_spectrum=envelope_order_spectrum(x, samples_per_rev),
        reconstruction=recon,
        kurtosis_raw=float(pearson_kurtosis(x)),
        kurtosis_reconstructed=float(pearson_kurtosis(recon.signal)),
        ser=sideband_energy_ratio(
            x,
            samples_per_rev,
            mesh_order,
            abnormal_order,
            harmonics=harmonics,
            n_sidebands=n_sidebands,
            mesh_atol=mesh_atol,
        ),
    )
