"""What a baseline takes: its healthy recordings, each at its load, and its settings.

:class:`~.baseline.BaselineFitter` fits them; the names it may tune are the model's
structural values (:data:`planetias.model.structure.STRUCTURAL_VALUES`) and
:data:`PARAMETER_CANDIDATES`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from planetias.model.planet_positions import is_position_error
from planetias.model.structure import structural_value

from .baseline_selection import PRIOR_STD
from .data import MeasuredIAS
from .fit import SolverSettings

__all__ = [
    "IDENTIFIED_STD",
    "MAX_RATIO",
    "PARAMETER_CANDIDATES",
    "BaselineRecord",
    "BaselineSettings",
]

PARAMETER_CANDIDATES = ("mesh_damping_ratio", "mesh_stiffness_factor")
"""Candidates that are entries of the model's parameter vector (the others are structural)."""

IDENTIFIED_STD = 0.1
"""A value is tuned when the recordings tell it to this relative standard deviation [-]."""

#: Bound on each tuned value's ratio to the scenario's, both ways [-].
MAX_RATIO = 5.0


@dataclass(frozen=True)
class BaselineRecord:
    """One healthy recording at one operating point.

    Attributes
    ----------
    data : MeasuredIAS
    load_torque : float
        Its load [N m], as given (not fitted).
    """

    data: MeasuredIAS
    load_torque: float

    def __post_init__(self) -> None:
        if not isinstance(self.data, MeasuredIAS):
            raise TypeError(f"data={type(self.data).__name__} must be a MeasuredIAS")
        load = self.load_torque
        if isinstance(load, bool) or not (isinstance(load, int | float) and math.isfinite(load)):
            raise ValueError(f"load_torque={load!r} N m must be a finite number")
        if load <= 0:
            raise ValueError(
                f"load_torque={load!r} N m: a baseline needs a loaded recording (without load "
                "the meshes do not move the carrier)"
            )


@dataclass(frozen=True)
class BaselineSettings:
    """What a baseline may tune and how closely.

    Attributes
    ----------
    candidates : tuple of str or None
        Values it may tune (names of :data:`~planetias.model.structure.STRUCTURAL_VALUES`,
        :data:`PARAMETER_CANDIDATES` and the planets' position errors,
        ``planet_i_position_error`` for ``i = 1..N-1``); None: every one that enters the
        model.
    identified_std : float
        Largest relative standard deviation of a tuned value, every other value free [-].
    prior_std : float
        How well the scenario's values are known: the standard deviation of each value's
        log-ratio before the recordings [-] (:data:`.baseline_selection.PRIOR_STD`).
    solver : SolverSettings
    rounds : int
        Most fits: another follows when the optimum informs a value held at the start [-].
    remove_drift : bool
        Divide a slow drift of the mean speed out of every recording first.
    positions : bool
        Fit the planets' position errors too (planets 1..N-1, :mod:`.baseline_positions`),
        where the scenario's are not known; on gearbox P, whose planets are 0.05 deg off
        the scenario's, they are what explains its recordings. Off by default: on the
        paper's gearbox B the fit with them needs a second pass in other units, and A the
        mirror's refit to hold them, and the default has not been measured on every family
        (docs/validation.md 11.3, docs/performance.md section 9).
    """

    candidates: tuple | None = None
    identified_std: float = IDENTIFIED_STD
    prior_std: float = PRIOR_STD
    solver: SolverSettings = field(default_factory=lambda: SolverSettings(max_iterations=60))
    rounds: int = 3
    remove_drift: bool = True
    positions: bool = False

    def __post_init__(self) -> None:
        if self.candidates is not None:
            if isinstance(self.candidates, str):
                raise TypeError(f"candidates={self.candidates!r} must be a sequence of names")
            names = tuple(self.candidates)
            for name in names:
                if name not in PARAMETER_CANDIDATES and not is_position_error(name):
                    structural_value(name)  # ValueError listing the names
            object.__setattr__(self, "candidates", names)
        for name in ("identified_std", "prior_std"):
            s = getattr(self, name)
            if isinstance(s, bool) or not (isinstance(s, int | float) and 0 < s < 10):
                raise ValueError(f"{name}={s!r} must be a number in (0, 10)")
        if isinstance(self.rounds, bool) or not isinstance(self.rounds, int) or self.rounds < 1:
            raise ValueError(f"rounds={self.rounds!r} must be an integer >= 1")
