"""What a signal says: spectra, reconstruction, indicators and encoder processing.

Pure functions over numpy arrays in the style of ``scipy.signal``; imports only numpy and scipy.
Signals are sampled at equal angles of the reference shaft (the carrier for the paper's encoder),
``samples_per_rev`` per revolution, and every frequency is an *order* [cycles/rev].
"""

from .analysis import AbnormalAnalysis, analyze_abnormal
from .carrier_diagnosis import (
    CarrierDiagnosis,
    analysis_length,
    diagnose_carrier_ias,
    periods_length,
)
from .encoder import EncoderIAS, ias_from_pulse_times, ias_quantization_bound, quantize_pulse_times
from .encoder_artefacts import add_encoder_artefacts
from .encoder_signals import encoder_channels
from .envelope import analytic_signal, envelope, envelope_order_spectrum
from .exact_orders import OrderAmplitudes, amplitudes_at_orders, commensurate_length, fit_sinusoids
from .gear_orders_check import GearOrdersCheck, check_gear_orders
from .indicators import fm0, fm4, m6a, m8a, na4, pearson_kurtosis
from .line_spacing import LineSpacingError, estimate_line_spacing_error, remove_line_spacing_error
from .noise_by_kind import NoiseByKind, noise_by_kind
from .order_spectrum import WINDOWS, OrderSpectrum, bin_offsets, order_spectrum
from .pulse_quality import PulseTrainReport, check_pulse_train
from .reconstruction import AbnormalReconstruction, abnormal_order_sequence, reconstruct_abnormal
from .sampled_edges import QuadratureEdges, quadrature_edges, rising_edges, threshold_crossings
from .sideband import SidebandEnergyRatio, sideband_energy_ratio, sideband_orders
from .synchronous_average import (
    SynchronousAverage,
    difference_signal,
    regular_signal,
    residual_signal,
    synchronous_average,
)
from .verdict import LABELS, Verdict, classify_condition

__all__ = [
    "LABELS",
    "WINDOWS",
    "AbnormalAnalysis",
    "AbnormalReconstruction",
    "CarrierDiagnosis",
    "EncoderIAS",
    "GearOrdersCheck",
    "LineSpacingError",
    "NoiseByKind",
    "OrderAmplitudes",
    "OrderSpectrum",
    "PulseTrainReport",
    "QuadratureEdges",
    "SidebandEnergyRatio",
    "SynchronousAverage",
    "Verdict",
    "abnormal_order_sequence",
    "add_encoder_artefacts",
    "amplitudes_at_orders",
    "analysis_length",
    "analytic_signal",
    "analyze_abnormal",
    "bin_offsets",
    "check_gear_orders",
    "check_pulse_train",
    "classify_condition",
    "commensurate_length",
    "diagnose_carrier_ias",
    "difference_signal",
    "encoder_channels",
    "envelope",
    "envelope_order_spectrum",
    "estimate_line_spacing_error",
    "fit_sinusoids",
    "fm0",
    "fm4",
    "ias_from_pulse_times",
    "ias_quantization_bound",
    "m6a",
    "m8a",
    "na4",
    "noise_by_kind",
    "order_spectrum",
    "pearson_kurtosis",
    "periods_length",
    "quadrature_edges",
    "quantize_pulse_times",
    "reconstruct_abnormal",
    "regular_signal",
    "remove_line_spacing_error",
    "residual_signal",
    "rising_edges",
    "sideband_energy_ratio",
    "sideband_orders",
    "synchronous_average",
    "threshold_crossings",
]
