"""What a baseline found: the tuned values, the ones the recordings cannot tell, the fits."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["BaselineResult", "RecordFit", "TunedValue", "UntoldValue"]


@dataclass(frozen=True)
class TunedValue:
    """One value the recordings tell.

    Attributes
    ----------
    name, unit : str
    scenario : float
        The scenario's value [unit].
    estimate : float
        The tuned value [unit].
    relative_std : float
        Standard deviation of its logarithm: about its relative standard deviation [-]; of
        an ``additive`` value, its standard deviation [unit].
    interval95 : (float, float)
        95 % interval [unit] (log-normal: ``estimate exp(+-1.96 relative_std)``; additive:
        ``estimate +- 1.96 relative_std``).
    kind : {'tuned', 'combined'}
        Told on its own, or only in combination with others (``note`` says which).
    note : str
    additive : bool
        Carried as the value itself, not its log-ratio: a planet's position error, which may
        be zero (:mod:`.baseline_positions`).
    """

    name: str
    unit: str
    scenario: float
    estimate: float
    relative_std: float
    interval95: tuple
    kind: str = "tuned"
    note: str = ""
    additive: bool = False

    @property
    def change(self) -> float:
        """Estimate over the scenario's value, minus one [-]; of an additive value, the
        estimate less the scenario's [unit]."""
        if self.additive:
            return self.estimate - self.scenario
        return self.estimate / self.scenario - 1.0

    def to_dict(self) -> dict:
        """Plain JSON-ready fields."""
        return {
            "name": self.name,
            "unit": self.unit,
            "scenario": self.scenario,
            "estimate": self.estimate,
            "relative_std": self.relative_std,
            "interval95": list(self.interval95),
            "change": self.change,
            "kind": self.kind,
            "note": self.note,
            "additive": self.additive,
        }


@dataclass(frozen=True)
class UntoldValue:
    """A value left at the scenario's, and why.

    Attributes
    ----------
    name, unit : str
    value : float
        The scenario's value, kept [unit].
    reason : str
    relative_std : float
        What the recordings would tell it to, fitted with the tuned ones [-] (inf: nothing);
        a planet's position error's in radians.
    """

    name: str
    unit: str
    value: float
    reason: str
    relative_std: float

    def to_dict(self) -> dict:
        """Plain JSON-ready fields (an infinite std as None)."""
        std = self.relative_std if math.isfinite(self.relative_std) else None
        value = self.value if math.isfinite(self.value) else None
        return {
            "name": self.name,
            "unit": self.unit,
            "value": value,
            "reason": self.reason,
            "relative_std": std,
        }


@dataclass(frozen=True)
class RecordFit:
    """How the tuned model meets one recording.

    Attributes
    ----------
    source : str
    load_torque : float
        As given [N m].
    input_speed : float
        Fitted [rad/s].
    encoder_offset : float
        Fitted [rad].
    noise_rms : float
        One interval's noise [rad/s].
    residual_over_noise : float
        RMS of the weighted residuals over its phases: 1 where the model explains the
        recording to its noise [-].
    """

    source: str
    load_torque: float
    input_speed: float
    encoder_offset: float
    noise_rms: float
    residual_over_noise: float

    def to_dict(self) -> dict:
        """Plain JSON-ready fields."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class BaselineResult:
    """A gearbox's baseline.

    Attributes
    ----------
    tuned : tuple of TunedValue
    untold : tuple of UntoldValue
    correlation : ndarray (k, k)
        Of the tuned values' log-ratios.
    records : tuple of RecordFit
    information : dict
        ``rank``, ``candidates``, ``condition`` and ``singular_values`` of the candidates'
        information matrix, the operating points projected out.
    chi_square : float
    degrees_of_freedom : int
    converged : bool
    message : str
    iterations : int
    seconds : float
    parameters : PlanetaryModelParameters
        The scenario's gearbox with the tuned values.
    floor : float
        The model's numerical floor the residuals were weighted with [rad/s rms].
    prior_std : float
        The prior's standard deviation of every log-ratio [-].
    position_branches : tuple of dict
        The other orders of the fitted planets' position errors that fit the recordings as
        well (within 3.84 of chi-square): ``errors_deg`` (every planet's) and
        ``delta_chi_square``, best first (:func:`.baseline_positions.position_branches`).
    """

    tuned: tuple
    untold: tuple
    correlation: np.ndarray
    records: tuple
    information: dict
    chi_square: float
    degrees_of_freedom: int
    converged: bool
    message: str
    iterations: int
    seconds: float
    parameters: object
    floor: float
    prior_std: float = math.log(2.0)
    position_branches: tuple = ()

    @property
    def residual_over_noise(self) -> float:
        """``sqrt(chi-square / dof)`` over every recording [-]."""
        return math.sqrt(self.chi_square / max(self.degrees_of_freedom, 1))

    def value(self, name: str) -> TunedValue:
        """The tuned value of that name; KeyError naming the tuned ones."""
        for v in self.tuned:
            if v.name == name:
                return v
        raise KeyError(f"{name!r} was not tuned (tuned: {', '.join(v.name for v in self.tuned)})")

    def covariance(self) -> np.ndarray:
        """Covariance of the tuned values' log-ratios (k, k); an additive value's entries
        are of the value itself [rad]."""
        std = np.array([v.relative_std for v in self.tuned])
        return self.correlation * np.outer(std, std)

    def uncertainty(self, source: str = "", recordings: tuple = ()):
        """The :class:`.baseline_fold.TunedUncertainty` an identification against this
        baseline folds in (its tuned values, their covariance, the position branches)."""
        from .baseline_fold import TunedUncertainty

        branches = tuple(
            tuple(math.radians(e) for e in b["errors_deg"]) for b in self.position_branches
        )
        return TunedUncertainty(
            [v.name for v in self.tuned], self.covariance(), source, recordings, branches
        )

    def to_dict(self) -> dict:
        """The whole report, JSON-ready."""
        return {
            "tuned": [v.to_dict() for v in self.tuned],
            "untold": [v.to_dict() for v in self.untold],
            "correlation": {
                "names": [v.name for v in self.tuned],
                "matrix": np.asarray(self.correlation).tolist(),
            },
            "covariance_of_log_ratios": np.asarray(self.covariance()).tolist(),
            "records": [r.to_dict() for r in self.records],
            "information": dict(self.information),
            "chi_square": self.chi_square,
            "degrees_of_freedom": self.degrees_of_freedom,
            "residual_over_noise": self.residual_over_noise,
            "converged": self.converged,
            "message": self.message,
            "iterations": self.iterations,
            "seconds": self.seconds,
            "model_floor_rad_per_s": self.floor,
            "prior_std": self.prior_std,
            "position_branches": [dict(b) for b in self.position_branches],
        }
