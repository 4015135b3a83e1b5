"""What the gearbox must have been: identification of a sun-tooth fault and sun eccentricity.

From the carrier encoder's rising-edge times of one recording, the model's own symbolic
equations (:class:`~planetias.model.dynamics.PlanetaryModel`) are fitted by trust-region least
squares on exact derivatives (:mod:`planetias.model.collocation`) in two modes: the period
average against the periodic orbit (fast, the default) or the whole record from its first
state (records with a transient). Four candidate models -- healthy, localized fault,
eccentricity, both -- are fitted and compared by BIC; the estimates come with standard
deviations, 95 % intervals, correlations, the branches a 95 % statement cannot exclude, and
plain words where the carrier IAS cannot tell (a zero eccentricity's phase, a healthy tooth's
position, the eccentricity phase modulo 360/N degrees). A gearbox's own model is tuned from its
healthy recordings first (:class:`~.baseline.BaselineFitter`, model updating), so that later
recordings are judged against it.

>>> from planetias.estimation import Identifier, MeasuredIAS          # doctest: +SKIP
>>> data = MeasuredIAS.from_pulse_times(times, 2500, first_line=2)    # doctest: +SKIP
>>> result = Identifier(scenario.parameters, scenario.simulation, 2500).identify(data)
>>> result.verdict, result.estimates["tooth_stiffness_loss"]           # doctest: +SKIP

Imports model, diagnostics, casadi, numpy and scipy; never matplotlib or the scenarios room.
"""

from .baseline import BaselineFitter
from .baseline_inputs import BaselineRecord, BaselineSettings
from .baseline_result import BaselineResult
from .candidates import CANDIDATES, Candidate
from .data import MeasuredIAS, PeriodicAverage
from .fit import FitOutcome, PeriodicResiduals, SolverSettings, solve
from .identify import Identifier, identify
from .observation import EncoderObservation
from .prediction import PeriodicPrediction, lines_per_period
from .recording_quality import (
    RecordingError,
    RecordingMismatchError,
    RecordingQuality,
    assess_recording,
)
from .result import (
    Adequacy,
    CandidateFit,
    ConvergenceError,
    Estimate,
    Evidence,
    IdentificationResult,
    Symmetry,
)
from .settings import INCONCLUSIVE, MODES, IdentificationSettings
from .unknowns import (
    CONDITION_UNKNOWNS,
    DEFAULT_NUISANCE,
    NUISANCE_UNKNOWNS,
    OFFSET_UNKNOWNS,
    UNITS,
    EstimationProblem,
)

__all__ = [
    "CANDIDATES",
    "CONDITION_UNKNOWNS",
    "DEFAULT_NUISANCE",
    "INCONCLUSIVE",
    "MODES",
    "NUISANCE_UNKNOWNS",
    "OFFSET_UNKNOWNS",
    "UNITS",
    "Adequacy",
    "BaselineFitter",
    "BaselineRecord",
    "BaselineResult",
    "BaselineSettings",
    "Candidate",
    "CandidateFit",
    "ConvergenceError",
    "EncoderObservation",
    "Estimate",
    "EstimationProblem",
    "Evidence",
    "FitOutcome",
    "IdentificationResult",
    "IdentificationSettings",
    "Identifier",
    "MeasuredIAS",
    "PeriodicAverage",
    "PeriodicPrediction",
    "PeriodicResiduals",
    "RecordingError",
    "RecordingMismatchError",
    "RecordingQuality",
    "SolverSettings",
    "Symmetry",
    "assess_recording",
    "identify",
    "lines_per_period",
    "solve",
]
