"""How an identification is run (:class:`IdentificationSettings`) and what its verdicts mean."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .eccentricity_mechanism import mechanism
from .fit import SolverSettings
from .selection import CRITERIA
from .unknowns import DEFAULT_NUISANCE, NUISANCE_UNKNOWNS

__all__ = [
    "ADEQUACY_THRESHOLD",
    "FAULT_GEARS",
    "INCONCLUSIVE",
    "MODES",
    "IdentificationSettings",
]

MODES = ("periodic", "multiple_shooting")

ADEQUACY_THRESHOLD = 1.5
"""Default largest residual-to-noise ratio of an adequate model [-].

The ratio ``sqrt(chi2 / dof)`` of a model that explains the recording is 1 within
``sqrt(1/(2 dof))`` (0.03 for the 625 phases of the paper's set): 1.5 is far outside what the
noise makes, and below what a scenario that is wrong shows (a 30 mm gearbox fitted with the
20 mm scenario and no stiffness factor: 7.7)."""

INCONCLUSIVE = "inconclusive"
"""The verdict when even the best-fitting candidate does not explain the recording."""

FAULT_GEARS = ("sun", "ring", "planet")
"""The gears whose tooth faults the candidates fit (a planet's where the record shows a
signal periodic over its period: :mod:`.planet_candidates`)."""

REQUIRED_NUISANCE = ("input_speed", "load_torque")
"""The operating point is never known exactly: these are always estimated."""


def _positive_int(name: str, value) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name}={value!r} must be an integer >= 1")


@dataclass(frozen=True)
class IdentificationSettings:
    """How to identify.

    Attributes
    ----------
    mode : {'periodic', 'multiple_shooting'}
        ``periodic`` (default, fast): the period average against the periodic orbit.
        ``multiple_shooting``: the whole record from its first state, started from the
        periodic fits (records with a transient).
    nuisance : tuple of str
        Nuisance unknowns (:data:`~.unknowns.NUISANCE_UNKNOWNS`); ``input_speed`` and
        ``load_torque`` among them.
    criterion : {'bic', 'aic'}
        What selects the verdict.
    fault_candidates : int
        Teeth fitted after scoring [-].
    eccentricity_starts : int
        Eccentricity starts [-].
    screening_iterations : int
        Evaluations of every start after a candidate's first before it is compared [-].
    solver : SolverSettings
    adequacy_threshold : float
        Largest ``residual_over_noise`` of an adequate model [-] (> 1).
    remove_drift : bool
        Divide a slow drift of the mean speed out of the record first (periodic mode).
    eccentricity_model : {None, 'modulation', 'transmission_error'}
        How the eccentricity candidates' eccentricity acts (:mod:`.eccentricity_mechanism`);
        None: the scenario's.
    fault_gears : tuple of {'sun', 'ring', 'planet'}
        The gears whose tooth faults are candidates; the sun's always, the ring's and the
        planet's over their own periods (:mod:`.ring_candidates`, :mod:`.planet_candidates`;
        periodic mode).
    """

    mode: str = "periodic"
    nuisance: tuple = DEFAULT_NUISANCE
    criterion: str = "bic"
    fault_candidates: int = 2
    eccentricity_starts: int = 1
    screening_iterations: int = 3
    solver: SolverSettings = field(default_factory=SolverSettings)
    adequacy_threshold: float = ADEQUACY_THRESHOLD
    remove_drift: bool = True
    eccentricity_model: str | None = None
    fault_gears: tuple = FAULT_GEARS

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode={self.mode!r} is not one of {MODES}")
        if self.criterion not in CRITERIA:
            raise ValueError(f"criterion={self.criterion!r} is not one of {CRITERIA}")
        if isinstance(self.nuisance, str) or self.nuisance is None:
            raise ValueError(f"nuisance={self.nuisance!r} must be a sequence of names")
        nuisance = tuple(self.nuisance)
        bad = [n for n in nuisance if n not in NUISANCE_UNKNOWNS]
        if bad:
            raise ValueError(f"nuisance {bad} not among {NUISANCE_UNKNOWNS}")
        if len(set(nuisance)) != len(nuisance):
            raise ValueError(f"nuisance={nuisance!r} repeats a name")
        missing = [n for n in REQUIRED_NUISANCE if n not in nuisance]
        if missing:
            raise ValueError(
                f"nuisance={nuisance!r} lacks {missing}: the operating point (speed and load) "
                "is never known exactly and is always estimated"
            )
        object.__setattr__(self, "nuisance", nuisance)
        for name in ("fault_candidates", "eccentricity_starts", "screening_iterations"):
            _positive_int(name, getattr(self, name))
        if not isinstance(self.solver, SolverSettings):
            raise ValueError(f"solver={self.solver!r} must be a SolverSettings")
        threshold = self.adequacy_threshold
        if isinstance(threshold, bool) or not (
            isinstance(threshold, int | float) and math.isfinite(threshold) and threshold > 1.0
        ):
            raise ValueError(f"adequacy_threshold={threshold!r} must be a number > 1")
        if not isinstance(self.remove_drift, bool):
            raise ValueError(f"remove_drift={self.remove_drift!r} must be True or False")
        if self.eccentricity_model is not None:
            mechanism(self.eccentricity_model)
        gears = self.fault_gears
        if isinstance(gears, str) or not isinstance(gears, tuple | list):
            raise ValueError(f"fault_gears={gears!r} must be a sequence of {FAULT_GEARS}")
        if "sun" not in gears or any(g not in FAULT_GEARS for g in gears):
            raise ValueError(f"fault_gears={gears!r}: 'sun' and any of {FAULT_GEARS} only")
        object.__setattr__(self, "fault_gears", tuple(dict.fromkeys(gears)))
