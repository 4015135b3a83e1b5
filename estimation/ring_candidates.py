"""A ring tooth's fault among the candidates, fitted over the ring's excitation period.

A ring tooth meets every planet once a carrier turn, so its fault repeats every turn
(``Z_r`` mesh cycles; with a sun-fixed excitation beside it, ``lcm(Z_s, Z_r)``: a turn on
Table 1's set, 2,500 lines at 2500 PPR, four sun periods). Averaged over the sun's period its
lines leave the sun's candidates (they fall into the period scatter, which is taken for noise)
except those the sun's comb shares, so a ring fault reads as an eccentricity, a sun fault or
nothing adequate. Here the ring's candidates (:data:`.candidates.RING_CANDIDATES`) are fitted
against the record's average over the ring's period, with a model whose excitation holds the
ring's fault (``fault_locations=("ring",)``), and compared with the sun's candidates on that
same observation:

* a sun candidate's orbit repeats over the ring's period too, so its chi-square there is its
  own prediction repeated against the finer average, at its own optimum: the coarser average
  is the mean of the finer one's groups, and the two chi-squares differ by the scatter within
  the groups, the same for every sun candidate, so nothing is refitted;
* the BIC's sample count is the record's intervals for every candidate, so the criteria
  compare directly (:func:`.selection.compare`).

The ring teeth are told apart up to the classes of :func:`ring_tooth_classes` (on identical,
equally spaced planets with ``Z_r/N`` whole, tooth ``k`` and ``k + Z_r/N`` are the same fault
seen by the next planet). The symmetric carrier's classes are scored against the healthy
fit's residual (:func:`.starts.tooth_scores`; a carrier's position errors of a few hundredths
of a degree barely part a class's teeth, and a third of the directions is a third of the
work), and every tooth the carrier does part in the best classes is fitted. Beside an
eccentricity the starts are the eccentricity fit with the ring fault's tooth and loss, and
the ring fault's fit with the eccentricity's size and phase.

The ring's candidates are not fitted (the reason is in the notes) in the multiple-shooting
mode, for a period that is not a whole number of lines or a record shorter than two periods,
and where they cannot win: where the best ring tooth's linearised chi-square gain leaves the
ring's criterion above the best sun candidate's (:func:`cannot_win`), scored against the
healthy fit and, where only the ring fault beside the eccentricity could still win by that
score, against the eccentricity fit, its own base: the healthy fit's residual holds the
eccentricity's lines, which a ring tooth's signature shares in part, so the healthy score
let the ring's fits run on every eccentricity recording of the paper's set (their gain
beside the eccentricity was 7-15 against 500-650 beside the healthy fit; docs/performance.md
section 3). The ring fault beside an eccentricity is fitted where each is seen alone (its
criterion below the healthy fit's).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from planetias.model.dynamics import PARAMETER_NAMES
from planetias.model.fault_timing import excitation_lines, ring_tooth_offsets

from .beside_starts import beside_starts
from .candidates import RING_CANDIDATES, Ladder, Start
from .data import period_scatter_noise
from .period_prediction import RepeatedPrediction
from .reporting import condition_estimates
from .result import Estimate
from .severe_faults import severe_fault_start, the_better_fit
from .starts import tooth_scores

__all__ = [
    "RING_VERDICTS",
    "RingLadder",
    "RingOutcome",
    "cannot_win",
    "criterion_of",
    "ring_estimates",
    "ring_tooth_classes",
    "sun_fits_over",
]

RING_VERDICTS = {c.name: c.verdict for c in RING_CANDIDATES}
"""The verdict each ring candidate stands for."""

MIN_PERIODS = 2
"""Whole ring periods a record must hold for the ring's candidates [-]: with one, every
phase is a single interval and the average has no scatter to weigh it by."""


def ring_tooth_classes(gearset, symmetric: bool) -> int:
    """How many ring teeth the carrier's IAS can tell apart [-].

    ``symmetric``: identical, equally spaced planets (:func:`.eccentricity_mechanism.
    carrier_is_symmetric`); then a shift ``s`` of the ring tooth that maps the planets' ring
    contacts onto each other (``R_i + s`` a permutation of ``R_i``,
    :func:`~planetias.model.fault_timing.ring_tooth_offsets`) is the same fault, and the
    classes are the teeth below the least such shift. Otherwise every tooth is its own.
    """
    zr = int(gearset.ring_teeth)
    if not symmetric:
        return zr
    offsets = np.sort(np.mod(ring_tooth_offsets(gearset), zr))
    for shift in range(1, zr):
        if np.array_equal(np.sort(np.mod(offsets + shift, zr)), offsets):
            return shift
    return zr


def sun_fits_over(identifier, fits: dict, average, noise: float, floor: float) -> dict:
    """The sun candidates' fits with their chi-square against the ring period's ``average``
    (their prediction repeated; module notes), weighed as :class:`.fit.PeriodicResiduals`
    does with ``noise`` and ``floor`` [rad/s]: the fits' values, a new ``chi_square``,
    ``rss``, ``statistic_samples``."""
    repeated = RepeatedPrediction(identifier.prediction, average.lines)
    weights = average.weights(noise, floor)
    out = {}
    for name, fit in fits.items():
        p = np.array([fit.values[n] for n in PARAMETER_NAMES])
        predicted = repeated.ias(p, fit.values["encoder_offset"]) + fit.values["ias_offset"]
        difference = predicted - average.mean
        chi2 = float(np.sum((weights * difference) ** 2))
        rss = average.within_sum_of_squares + float(np.sum(average.counts * difference**2))
        out[name] = dataclasses.replace(
            fit,
            chi_square=chi2,
            rss=rss,
            residual_rms=math.sqrt(rss / fit.n_samples),
            statistic_samples=average.observed,
        )
    return out


def criterion_of(fit, criterion: str, extra: int = 0) -> float:
    """``chi_square`` plus the criterion's penalty, with ``extra`` unknowns more."""
    k = len(fit.unknowns) + (fit.fault_tooth is not None) + extra
    penalty = 2.0 * k if criterion == "aic" else k * math.log(fit.n_samples)
    return fit.chi_square + penalty


def cannot_win(rescored: dict, gains: dict, criterion: str) -> bool:
    """Whether no ring candidate can beat the best sun candidate (module notes).

    ``gains`` maps the sun fits a ring candidate is built on (``healthy`` for the ring fault,
    ``eccentricity`` for the ring fault beside it) to the best ring tooth's linearised
    chi-square gain there (exact for a small loss, and for a large one far above any
    penalty); each such candidate's criterion is estimated as its base's, less that gain,
    with the ring's two extra unknowns (its loss and tooth).
    """
    converged = [f for f in rescored.values() if f.converged]
    bases = [
        (rescored[name], gain)
        for name, gain in gains.items()
        if name in rescored and rescored[name].converged
    ]
    if not converged or not bases:
        return False
    best_sun = min(criterion_of(f, criterion) for f in converged)
    return min(criterion_of(f, criterion, 2) - gain for f, gain in bases) > best_sun


class RingLadder(Ladder):
    """The ring's candidates against the ring period's average (module notes).

    Parameters
    ----------
    identifier : Identifier
    data : MeasuredIAS
        The record, aligned and without its drift as the sun's candidates saw it.
    noise, floor : float
        Noise of one interval (the scatter about the sun period's average) and the model's
        floor [rad/s].
    progress : callable, optional

    Attributes
    ----------
    noise : float
        Noise of one interval from the scatter about the ring period's average [rad/s], at
        most ``noise``: a ring fault's lines off the sun's comb are scatter about the sun's
        average, and would be taken for noise there.
    """

    def __init__(self, identifier, data, noise, floor, progress=None):
        g = identifier.model.params.gearset
        self.lines = excitation_lines(g, identifier.ppr, sun=True, ring=True)
        periods = data.size // self.lines
        if periods < MIN_PERIODS:
            raise ValueError(
                f"the record holds {periods} ring period(s) of {self.lines} lines; the ring's "
                f"candidates need {MIN_PERIODS}"
            )
        average = data.periodic_average(self.lines)
        scatter = max(period_scatter_noise(data, average), 1e-12 * float(np.mean(data.speed)))
        super().__init__(identifier, average, min(noise, scatter), floor, {}, progress)
        self.prediction = identifier.gear_prediction("ring")
        self.classes = ring_tooth_classes(g, identifier.carrier_symmetric)
        # scored as if symmetric (a carrier's position errors of a few hundredths of a degree
        # barely part a class's teeth), and every tooth of the best classes fitted
        self.scored = ring_tooth_classes(g, True)

    def scores(self, fit) -> list:
        """Every ring tooth class scored against ``fit``'s residual over the ring's period."""
        res = self.residuals(fit.unknowns, fit.values)
        theta = res.problem.theta_of(fit.values)
        return tooth_scores(res, theta, res.jacobian(theta), range(self.scored), "ring")

    def fit_ring(self, sun_fits: dict, scores: list, notes: dict) -> dict:
        """The ring fault's fit, and beside the eccentricity where both are seen: the ring
        fault's and the eccentricity fit's criteria each below the healthy fit's."""
        fits = {"ring fault": self.run("ring fault", self._fault_starts(sun_fits, scores))}
        fits["ring fault"] = self._severe(fits["ring fault"], sun_fits, notes)
        ecc = sun_fits.get("eccentricity")
        criterion = self.settings.criterion
        healthy = criterion_of(sun_fits["healthy"], criterion)
        seen = [
            f is not None and f.converged and criterion_of(f, criterion) < healthy
            for f in (fits["ring fault"], ecc)
        ]
        if all(seen):
            fits["ring fault and eccentricity"] = self.run(
                "ring fault and eccentricity", self._both_starts(fits["ring fault"], ecc)
            )
        return fits

    def _severe(self, fault, sun_fits, notes):
        """The ring fault's fit, or a better one from a severe start (:mod:`.severe_faults`)."""
        start, note = severe_fault_start(
            self, fault, sun_fits["healthy"], range(self.classes), Start, "ring",
            others=sun_fits.values(),
        )  # fmt: skip
        if note is not None:
            notes["severe_ring_fault"] = note
        if start is None:
            return fault
        return the_better_fit(fault, self.run("ring fault", [start]))

    def _fault_starts(self, sun_fits, scores) -> list[Start]:
        healthy = sun_fits["healthy"].values
        top = scores[0].chi2_decrease
        chosen = [sc for sc in scores if sc.loss > 0 and sc.chi2_decrease >= 0.25 * top]
        chosen = chosen[: self.settings.fault_candidates] or scores[:1]
        members = range(0, self.classes, self.scored)  # the class's teeth the carrier parts
        return [
            Start(
                f"ring tooth {sc.tooth + shift}",
                sc.tooth + shift,
                dict(
                    healthy,
                    ring_fault_tooth=float(sc.tooth + shift),
                    ring_fault_loss=min(max(sc.loss, 0.02), 0.9),
                ),
            )
            for sc in chosen
            for shift in members
        ]

    def _both_starts(self, fault, ecc) -> list[Start]:
        loss = min(max(fault.values["ring_fault_loss"], 0.02), 0.9)
        placed = {"ring_fault_tooth": float(fault.fault_tooth), "ring_fault_loss": loss}
        symmetric = self.classes == self.scored  # the tooth stands for its class
        others = [
            tooth
            for tooth in range(int(fault.fault_tooth) % self.scored, self.classes, self.scored)
            if tooth != int(fault.fault_tooth)
        ]
        alternatives = [(t, dict(placed, ring_fault_tooth=float(t))) for t in others]
        return beside_starts(self, fault, ecc, placed, symmetric, alternatives)


@dataclasses.dataclass(frozen=True)
class RingOutcome:
    """The ring's candidates of one identification.

    Attributes
    ----------
    ladder : RingLadder
        Its average and prediction over the ring's period.
    rescored : dict of str -> CandidateFit
        The sun's candidates over the ring's period (:func:`sun_fits_over`).
    fits : dict of str -> CandidateFit
        The ring's candidates.
    """

    ladder: RingLadder
    rescored: dict
    fits: dict


def ring_estimates(identifier, name: str, ring: RingOutcome, notes: dict) -> dict:
    """The estimates where the ring candidate ``name`` is selected: the sun's estimates of
    the same verdict over the ring's fits (eccentricity, nuisance), with the loss and the
    tooth those of the ring's tooth."""
    view = dict(ring.rescored)
    view["localized fault"] = ring.fits["ring fault"]
    if "ring fault and eccentricity" in ring.fits:
        view["both"] = ring.fits["ring fault and eccentricity"]
    out = condition_estimates(identifier, RING_VERDICTS[name], view, notes)
    out["fault_tooth"] = _ring_tooth(identifier, ring.fits[name], ring.ladder.classes)
    return out


def _ring_tooth(identifier, fit, classes: int) -> Estimate:
    zr = int(identifier.model.params.gearset.ring_teeth)
    tooth = int(fit.fault_tooth)
    note = f"ring tooth {tooth}"
    if classes < zr:
        same = [tooth + classes * j for j in range(zr // classes)]
        note += (
            f", indistinguishable from ring teeth {same} in the carrier IAS (identical, "
            "equally spaced planets: each of them meets the next planet where this one meets "
            "the first)"
        )
    others = [
        st
        for st in fit.starts
        if st["converged"] and st.get("tooth") is not None and st["tooth"] != tooth
    ]
    if others:
        nearest = min(others, key=lambda st: st["chi_square"])
        gap = nearest["chi_square"] - fit.chi_square
        if gap >= 0:
            note += f"; the next-best ring tooth ({nearest['start']}) fits worse by {gap:.4g}"
    return Estimate("fault_tooth", tooth, None, None, "tooth", True, note)
