"""What an identification returns: estimates with their uncertainty, fits, evidence.

Frozen dataclasses, in SI (angles of the eccentricity phase in degrees where the name says
``_deg``). :meth:`Identification.summary` gives the plain-JSON view the command line prints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .recording_quality import RecordingQuality

__all__ = [
    "Adequacy",
    "CandidateFit",
    "ConvergenceError",
    "Estimate",
    "Evidence",
    "IdentificationResult",
    "Symmetry",
]


@dataclass(frozen=True)
class Estimate:
    """One estimated quantity.

    Attributes
    ----------
    name : str
        What it is, e.g. ``tooth_stiffness_loss``.
    value : float or None
        The estimate [unit]; None where there is nothing to estimate (the phase of no
        eccentricity).
    std : float or None
        Standard deviation [unit] (``inf`` along a direction the data do not constrain;
        None for a value fixed by the selected model).
    ci95 : tuple of float or None
        95 % interval [unit]: ``value +- 1.96 std`` clipped to the physical range, or
        ``[0, upper bound]`` for an effect the selected model does not have.
    unit : str
        Unit of value, std and ci95.
    identifiable : bool
        False when the recording cannot tell this quantity (``note`` says why).
    note : str
        Plain words: why not identifiable, what it is equivalent to, where it came from.
    """

    name: str
    value: float | None
    std: float | None
    ci95: tuple | None
    unit: str
    identifiable: bool = True
    note: str = ""

    def as_dict(self) -> dict:
        """Plain JSON data."""
        return {
            "value": _plain(self.value),
            "std": _plain(self.std),
            "ci95": None if self.ci95 is None else [_plain(v) for v in self.ci95],
            "unit": self.unit,
            "identifiable": self.identifiable,
            "note": self.note,
        }


def _plain(value):
    if value is None:
        return None
    value = float(value)
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return value


@dataclass(frozen=True)
class Symmetry:
    """The carrier IAS's blind spot: identical, equally spaced planets that mesh in phase.

    Attributes
    ----------
    planets : int
        N [-].
    tooth_shift : int or None
        Sun teeth between neighbouring planets, Z_s/N, when a whole number (the symmetry
        holds); None otherwise.
    phase_period_deg : float
        The eccentricity phase is identifiable modulo this [deg]: 360/N when the symmetry
        holds, 360 otherwise.
    note : str
        The explanation in words.
    """

    planets: int
    tooth_shift: int | None
    phase_period_deg: float
    note: str


@dataclass(frozen=True)
class CandidateFit:
    """One candidate model fitted to the recording.

    Attributes
    ----------
    candidate : str
        ``healthy``, ``localized fault``, ``eccentricity`` or ``both``.
    unknowns : tuple of str
        The estimated quantities.
    values : dict
        Every physical value at the end (estimated and fixed) [SI].
    fault_tooth : int or None
        The sun tooth carrying the fault (a representative, see :class:`Symmetry`).
    converged : bool
        Whether Gauss-Newton converged.
    message : str
        The solver's last word.
    rss : float
        Sum of squared IAS residuals over the whole record [rad^2/s^2].
    chi_square : float
        Sum of the squared scaled residuals the fit minimised [-] (what selects the model
        and what :class:`Adequacy` tests).
    statistic_samples : int
        Residuals behind ``chi_square`` [-]: the L phase means of the period average, or
        every sample in multiple shooting.
    n_samples : int
        IAS samples of the record [-].
    residual_rms : float
        ``sqrt(rss / n_samples)`` [rad/s].
    iterations : int
        Jacobian evaluations (all starts) [-].
    seconds : float
        Wall time (all starts) [s].
    std : dict
        Standard deviation of each unknown [SI] (``inf`` where not identifiable).
    covariance : ndarray (k, k) or None
        Covariance of the unknowns [SI], residual variance times ``(J^T J)^+``.
    correlation : ndarray (k, k) or None
        Correlation matrix of the unknowns [-] (NaN in rows of non-identifiable ones).
    starts : tuple of dict
        The starts tried: label, tooth, the chi-square reached, whether it converged, and
        the eccentricity's size and phase where the candidate has one.
    promised_chi_square : float
        For a fit that did not converge: the chi-square its last Gauss-Newton step promised
        (its last linearisation's optimum; NaN when converged).
    """

    candidate: str
    unknowns: tuple
    values: dict
    fault_tooth: int | None
    converged: bool
    message: str
    rss: float
    chi_square: float
    statistic_samples: int
    n_samples: int
    residual_rms: float
    iterations: int
    seconds: float
    std: dict = field(default_factory=dict)
    covariance: np.ndarray | None = None
    correlation: np.ndarray | None = None
    starts: tuple = ()
    promised_chi_square: float = math.nan

    @property
    def dof(self) -> int:
        """Degrees of freedom of ``chi_square``: residuals less the unknowns [-]."""
        k = len(self.unknowns) + (1 if self.fault_tooth is not None else 0)
        return max(self.statistic_samples - k, 1)

    def last_iterate(self) -> dict:
        """The unknowns where the solver stopped (plain data; not an estimate)."""
        out = {name: float(self.values[name]) for name in self.unknowns}
        if self.fault_tooth is not None:
            out["fault_tooth"] = self.fault_tooth
        return out

    def alternatives(self) -> list[dict]:
        """The other converged starts a 95 % statement cannot exclude, with their
        chi-square difference (``delta_chi_square`` below 3.84), best first."""
        from .uncertainty import CHI2_1_95

        best = self.chi_square
        out = []
        for st in self.starts:
            delta = st["chi_square"] - best
            same = st.get("tooth") == self.fault_tooth and abs(delta) < 1e-9 * max(best, 1.0)
            if st["converged"] and not same and delta < CHI2_1_95:
                out.append(dict(st, delta_chi_square=delta))
        return sorted(out, key=lambda st: st["delta_chi_square"])


@dataclass(frozen=True)
class Adequacy:
    """Whether the selected model explains the recording at all.

    Model selection picks the best candidate even when none fits; this says whether the best
    one's residual is what the noise (and the prediction's numerical floor) leaves.

    Attributes
    ----------
    residual_over_noise : float
        ``sqrt(chi2 / dof)`` of the selected fit: 1 when its residual is the noise [-].
    threshold : float
        Above it the model is not adequate [-].
    adequate : bool
    chi_square : float
        [-].
    dof : int
        Residuals less unknowns [-].
    noise_rms : float
        Noise of one interval measured from the recording (period scatter) [rad/s].
    model_floor : float
        The prediction's own numerical error, the same in every period [rad/s rms].
    message : str
        Plain words; what to check when not adequate.
    """

    residual_over_noise: float
    threshold: float
    adequate: bool
    chi_square: float
    dof: int
    noise_rms: float
    model_floor: float
    message: str

    def as_dict(self) -> dict:
        """Plain JSON data."""
        return {
            "residual_over_noise": _plain(self.residual_over_noise),
            "threshold": self.threshold,
            "adequate": self.adequate,
            "chi_square": _plain(self.chi_square),
            "dof": self.dof,
            "noise_rms": _plain(self.noise_rms),
            "model_floor": _plain(self.model_floor),
            "message": self.message,
        }


@dataclass(frozen=True)
class Evidence:
    """Information criteria of one candidate.

    Attributes
    ----------
    candidate : str
    n_unknowns : int
        Estimated quantities k (the fault tooth counts as one) [-].
    converged : bool
    rss : float
        [rad^2/s^2].
    log_likelihood : float
        ``-chi2/2``: Gaussian with the known scale of the residuals, up to a constant
        common to every candidate [-].
    aic, bic : float
        ``2k - 2 logL`` and ``k ln n - 2 logL`` [-].
    delta_aic, delta_bic : float
        Above the best candidate [-].
    akaike_weight, bic_weight : float
        ``exp(-delta/2)`` normalised over the converged candidates [-].
    strength : str
        Kass and Raftery's words for ``delta_bic`` against the selected model.
    """

    candidate: str
    n_unknowns: int
    converged: bool
    rss: float
    log_likelihood: float
    aic: float
    bic: float
    delta_aic: float
    delta_bic: float
    akaike_weight: float
    bic_weight: float
    strength: str


@dataclass(frozen=True)
class IdentificationResult:
    """The identified condition of the gearbox, with its evidence.

    Attributes
    ----------
    verdict : str
        ``healthy``, ``localized fault``, ``eccentricity`` or ``both``; ``inconclusive``
        when even the best-fitting candidate does not explain the recording (``adequacy``).
    criterion : str
        ``bic`` or ``aic``: what chose the best-fitting candidate.
    estimates : dict of str -> Estimate
        ``tooth_stiffness_loss``, ``eccentricity_depth`` (Eq. 14's modulation) or
        ``eccentricity_offset_um`` (the offset's transmission error), ``eccentricity_phase_deg``,
        ``fault_tooth`` and the nuisance quantities, from the selected model.
    selected : CandidateFit
        The selected model's fit.
    fits : dict of str -> CandidateFit
        Every candidate's fit.
    evidence : tuple of Evidence
        Information criteria of every candidate.
    quality : RecordingQuality
        What the recording offered.
    symmetry : Symmetry
        What the carrier IAS cannot tell apart.
    mode : str
        ``periodic`` or ``multiple_shooting``.
    iterations : int
        Jacobian evaluations of all fits [-].
    seconds : float
        Wall time of the identification [s].
    residual_rms : float
        RMS IAS residual of the selected model over the record [rad/s].
    fit_curves : dict
        Arrays for the figures: ``angle`` [rad], ``measured``, ``predicted`` [rad/s] (the
        period average and the selected model's orbit, or the whole record in multiple
        shooting), ``residual`` [rad/s].
    tooth_scores : dict
        Chi-square decrease a fault on each candidate tooth would bring, linearised from the
        healthy fit [-].
    alternatives : tuple of dict
        Other (tooth, phase) branches of the selected candidate that fit within a 95 %
        chi-square margin (:meth:`CandidateFit.alternatives`), in the report's convention.
    line_shift : int
        Whole encoder lines added to the recording's line numbers to align it with the model
        (:func:`~.preparation.coarse_search`) [-].
    adequacy : Adequacy or None
        Whether the best-fitting candidate explains the recording.
    best_candidate : str
        The candidate the criterion selected (the verdict, unless ``inconclusive``).
    speed_drift_percent : float
        Slow change of the mean speed over the record that was divided out before the
        period average, peak to peak [% of the mean] (NaN when not assessed).
    eccentricity_model : str
        How the eccentricity candidates' eccentricity acted: ``modulation`` or
        ``transmission_error`` (:mod:`.eccentricity_mechanism`).
    baseline : dict or None
        The baseline the scenario was tuned by (its report, recordings and tuned values'
        standard deviations), whose uncertainty the intervals hold.
    explanations : tuple of dict
        When no candidate is adequate: the structural values that, freed, would lower the
        chi-square most (:func:`.baseline_fold.explaining_values`).
    fault_gear : {'sun', 'ring', 'planet'} or None
        The gear of the selected candidate's tooth fault (None: no fault, or inconclusive).
    gears_fitted : tuple of str
        The gears whose tooth faults were among the fitted candidates.
    notes : dict
        What was done beside the sun's candidates (``ring_candidates``: fitted, or why not).
    """

    verdict: str
    criterion: str
    estimates: dict
    selected: CandidateFit
    fits: dict
    evidence: tuple
    quality: RecordingQuality
    symmetry: Symmetry
    mode: str
    iterations: int
    seconds: float
    residual_rms: float
    fit_curves: dict = field(default_factory=dict)
    tooth_scores: dict = field(default_factory=dict)
    alternatives: tuple = ()
    line_shift: int = 0
    adequacy: Adequacy | None = None
    best_candidate: str = ""
    speed_drift_percent: float = math.nan
    eccentricity_model: str = "modulation"
    baseline: dict | None = None
    explanations: tuple = ()
    fault_gear: str | None = None
    gears_fitted: tuple = ("sun",)
    notes: dict = field(default_factory=dict)

    @property
    def conclusive(self) -> bool:
        """True when the verdict is a condition (the best candidate is adequate)."""
        return self.verdict != "inconclusive"

    def summary(self) -> dict:
        """Plain JSON data: the estimates, the verdict and its evidence, the figures behind."""
        est = {name: e.as_dict() for name, e in self.estimates.items()}
        sel = self.selected
        names = list(sel.unknowns)
        correlation = None
        if sel.correlation is not None:
            correlation = {
                "names": names,
                "matrix": [[_plain(v) for v in row] for row in np.asarray(sel.correlation)],
            }
        out = {
            "verdict": self.verdict,
            "best_candidate": self.best_candidate or self.verdict,
            "criterion": self.criterion,
            "eccentricity_model": self.eccentricity_model,
            "adequacy": None if self.adequacy is None else self.adequacy.as_dict(),
            "estimates_are": (
                "estimates of the selected model"
                if self.conclusive
                else "the last iterate of the best-fitting candidate, not estimates: it does "
                "not explain the recording"
            ),
            **est,
            "residual_rms": self.residual_rms,
            "noise_rms": self.quality.noise_rms,
            "speed_drift_percent": _plain(self.speed_drift_percent),
            "iterations": self.iterations,
            "seconds": self.seconds,
            "converged": True,
            "mode": self.mode,
            "fault_gear": self.fault_gear,
            "gears_fitted": list(self.gears_fitted),
            "identification_notes": {
                k: v if v is None or isinstance(v, int) else str(v) for k, v in self.notes.items()
            },
            "baseline": self.baseline,
            "residual_explained_by": [
                {k: (_plain(v) if isinstance(v, float) else v) for k, v in e.items()}
                for e in self.explanations
            ],
            "correlation": correlation,
            "evidence": [
                {k: (_plain(v) if isinstance(v, float) else v) for k, v in e.__dict__.items()}
                for e in self.evidence
            ],
            "symmetry": dict(self.symmetry.__dict__),
            "tooth_scores": {str(k): _plain(v) for k, v in self.tooth_scores.items()},
            "alternatives": [
                {k: (_plain(v) if isinstance(v, float) else v) for k, v in a.items()}
                for a in self.alternatives
            ],
            "line_shift": self.line_shift,
            "recording": {
                k: (_plain(v) if isinstance(v, float) else v)
                for k, v in self.quality.__dict__.items()
            },
            "fits": {
                name: {
                    "converged": f.converged,
                    "message": f.message,
                    "chi_square": _plain(f.chi_square),
                    "residual_over_noise": _plain(math.sqrt(f.chi_square / f.dof)),
                    "unknowns": list(f.unknowns),
                    "fault_tooth": f.fault_tooth,
                    "residual_rms": f.residual_rms,
                    "iterations": f.iterations,
                    "seconds": f.seconds,
                    "values": {k: _plain(f.values[k]) for k in f.unknowns},
                    "std": {k: _plain(v) for k, v in f.std.items()},
                    "starts": [
                        {k: (_plain(v) if isinstance(v, float) else v) for k, v in st.items()}
                        for st in f.starts
                    ],
                }
                for name, f in self.fits.items()
            },
        }
        return out


class ConvergenceError(RuntimeError):
    """A fit that did not converge; nothing from it is an estimate.

    Attributes
    ----------
    fit : CandidateFit
        The fit that failed, with its last iterate (:meth:`CandidateFit.last_iterate`).
    fits : dict
        Every fit done before the failure.
    """

    def __init__(self, message: str, fit: CandidateFit, fits: dict | None = None):
        super().__init__(message)
        self.fit = fit
        self.fits = dict(fits or {})
