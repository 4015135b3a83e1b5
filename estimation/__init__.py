"""What the gearbox must have been: identification of a sun-tooth fault and sun eccentricity.

From the carrier encoder's rising-edge times of one recording, the model's own symbolic
equations (:class:`~planetias.model.dynamics.PlanetaryModel`) are fitted by Gauss-Newton in
two modes: the period average against the periodic orbit (fast, the default) or the whole
record by multiple shooting (records with transients). Four candidate models -- healthy,
localized fault, eccentricity, both -- are fitted and compared by BIC; the estimates come
with standard deviations, 95 % intervals, correlations and plain words where the carrier IAS
cannot tell (a zero eccentricity's phase, a healthy tooth's position, the eccentricity phase
modulo 360/N degrees).

>>> from planetias.estimation import Identifier, MeasuredIAS          # doctest: +SKIP
>>> data = MeasuredIAS.from_pulse_times(times, 2500, first_line=2)    # doctest: +SKIP
>>> result = Identifier(scenario.parameters, scenario.simulation, 2500).identify(data)
>>> result.verdict, result.estimates["tooth_stiffness_loss"]           # doctest: +SKIP

Imports model, diagnostics, casadi, numpy and scipy; never matplotlib or the scenarios room.
"""

from .data import (
    MeasuredIAS,
    PeriodicAverage,
    RecordingError,
    RecordingMismatchError,
    RecordingQuality,
    assess_recording,
)
from .identify import INCONCLUSIVE, MODES, IdentificationSettings, Identifier, identify
from .observation import EncoderObservation
from .problem import (
    CANDIDATES,
    CONDITION_UNKNOWNS,
    DEFAULT_NUISANCE,
    NUISANCE_UNKNOWNS,
    EstimationProblem,
)
from .result import (
    Adequacy,
    CandidateFit,
    ConvergenceError,
    Estimate,
    Evidence,
    Identification,
    Symmetry,
)
from .solve import GaussNewtonSettings, SolverOutcome, gauss_newton
from .twin import ideal_pulse_times

__all__ = [
    "CANDIDATES",
    "CONDITION_UNKNOWNS",
    "DEFAULT_NUISANCE",
    "INCONCLUSIVE",
    "MODES",
    "NUISANCE_UNKNOWNS",
    "Adequacy",
    "CandidateFit",
    "ConvergenceError",
    "EncoderObservation",
    "Estimate",
    "EstimationProblem",
    "Evidence",
    "GaussNewtonSettings",
    "Identification",
    "IdentificationSettings",
    "Identifier",
    "MeasuredIAS",
    "PeriodicAverage",
    "RecordingError",
    "RecordingMismatchError",
    "RecordingQuality",
    "SolverOutcome",
    "Symmetry",
    "assess_recording",
    "gauss_newton",
    "ideal_pulse_times",
    "identify",
]
