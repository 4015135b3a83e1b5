"""How an identification is run (:class:`IdentificationSettings`) and what its verdicts mean."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .eccentricity_mechanism import mechanism
from .problem import DEFAULT_NUISANCE, NUISANCE_UNKNOWNS
from .selection import CRITERIA
from .solve import GaussNewtonSettings

__all__ = ["ADEQUACY_THRESHOLD", "INCONCLUSIVE", "MODES", "IdentificationSettings"]

MODES = ("periodic", "multiple_shooting")

ADEQUACY_THRESHOLD = 1.5
"""Default largest residual-to-noise ratio of an adequate model [-].

The ratio ``sqrt(chi2 / dof)`` of a model that explains the recording is 1 within
``sqrt(1/(2 dof))`` (0.03 for the 625 phases of the paper's set): 1.5 is far outside what the
noise makes, and below what a scenario that is wrong shows (a 30 mm gearbox fitted with the
20 mm scenario and no stiffness factor: 7.7; issue 9)."""

INCONCLUSIVE = "inconclusive"
"""The verdict when even the best-fitting candidate does not explain the recording."""


@dataclass(frozen=True)
class IdentificationSettings:
    """How to identify.

    Attributes
    ----------
    mode : {'periodic', 'multiple_shooting'}
        ``periodic`` (default, fast): the period average against the periodic orbit.
        ``multiple_shooting``: the whole record, shooting nodes every ``node_lines`` lines,
        started from the periodic fits (records with transients).
    nuisance : tuple of str
        Nuisance unknowns (see :data:`~.problem.NUISANCE_UNKNOWNS`).
    criterion : {'bic', 'aic'}
        What selects the verdict.
    fault_candidates : int
        Teeth tried after scoring [-].
    eccentricity_starts : int
        Eccentricity starts [-] (one: the seed grid's best; the phase landscape repeats
        every 360/N degrees with one basin in each period, measured).
    screening_iterations : int
        Iterations of every start after the first, from the first's optimum, before it is
        compared with it [-].
    solver : GaussNewtonSettings
    jit : bool
        JIT-compile the state integrator (gcc).
    threads : int
        Threads for the finite-difference integrations.
    node_lines : int or None
        Lines per shooting interval (multiple shooting; default one excitation period).
    adequacy_threshold : float
        Largest ``residual_over_noise`` of an adequate model [-] (see
        :func:`.conclusion.adequacy`).
    remove_drift : bool
        Divide a slow drift of the mean speed out of the record before the period average
        (periodic mode; :meth:`.data.MeasuredIAS.without_drift`).
    eccentricity_model : {None, 'modulation', 'transmission_error'}
        How the eccentricity candidates' eccentricity acts (:mod:`.eccentricity_mechanism`):
        Eq. 14's depth or the sun's offset [um]; None: the scenario's
        (:func:`.eccentricity_mechanism.default_mechanism`).
    """

    mode: str = "periodic"
    nuisance: tuple = DEFAULT_NUISANCE
    criterion: str = "bic"
    fault_candidates: int = 2
    eccentricity_starts: int = 1
    screening_iterations: int = 2
    solver: GaussNewtonSettings = field(default_factory=GaussNewtonSettings)
    jit: bool = True
    threads: int = 2
    node_lines: int | None = None
    adequacy_threshold: float = ADEQUACY_THRESHOLD
    remove_drift: bool = True
    eccentricity_model: str | None = None

    def __post_init__(self) -> None:
        if not (
            isinstance(self.adequacy_threshold, int | float)
            and math.isfinite(self.adequacy_threshold)
            and self.adequacy_threshold > 1.0
        ):
            raise ValueError(f"adequacy_threshold={self.adequacy_threshold!r} must be > 1")
        if self.nuisance is None or not tuple(self.nuisance):
            raise ValueError(
                f"nuisance={self.nuisance!r} is empty: at least input_speed and load_torque "
                "must be estimated (the operating point is never known exactly)"
            )
        if self.mode not in MODES:
            raise ValueError(f"mode={self.mode!r} is not one of {MODES}")
        if self.eccentricity_model is not None:
            mechanism(self.eccentricity_model)
        if self.criterion not in CRITERIA:
            raise ValueError(f"criterion={self.criterion!r} is not one of {CRITERIA}")
        bad = [n for n in self.nuisance if n not in NUISANCE_UNKNOWNS]
        if bad:
            raise ValueError(f"nuisance {bad} not among {NUISANCE_UNKNOWNS}")
        for name in ("fault_candidates", "eccentricity_starts", "screening_iterations"):
            value = getattr(self, name)
            if isinstance(value, bool) or int(value) != value or value < 1:
                raise ValueError(f"{name}={value!r} must be a positive integer")
