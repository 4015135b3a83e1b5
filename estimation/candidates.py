"""The candidate models, their starts, and how each is fitted against one period average.

The candidates are data (:data:`CANDIDATES`): which condition each holds. Every candidate's
unknowns are its condition's and the nuisance unknowns; its starts come from the fits before
it (:meth:`Ladder.fit_all`):

1. *healthy*: the nuisance unknowns from the coarse search's start;
2. *localized fault*: every tooth of the symmetry class scored against the healthy residual
   (:func:`.starts.tooth_scores`), the best ones fitted;
3. *eccentricity*: seeded from probes (Eq. 14's depth) or the exact linear signature (the
   sun's offset) against the healthy residual;
4. *both*: the fault fit's tooth, and the best tooth scored again beside the eccentricity fit,
   each with the eccentricity turned by ``360 j / N`` (a fault beside an eccentricity is a
   different pair for every turn), and the two nested optima each with the other effect
   small.

A candidate's first start is fitted to convergence; every other start is rebuilt from that
optimum with only what it varies changed (its tooth, its turn), fitted for a few evaluations
and continued to convergence when it comes within a 95 % chi-square margin of the best. All the
converged starts are kept: the ones the 95 % margin cannot exclude are the ambiguity the
report states (tooth and phase as the pair they are).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .fit import PeriodicResiduals, solve
from .result import CandidateFit
from .severe_faults import severe_fault_start, the_better_fit
from .starts import eccentricity_seeds, offset_seeds, tooth_scores
from .uncertainty import CHI2_1_95, Z95, correlation, covariance, depth_and_phase
from .unknowns import FAULT_LOSSES, EstimationProblem, fault_loss_of

__all__ = [
    "CANDIDATES",
    "PLANET_CANDIDATES",
    "RING_CANDIDATES",
    "Candidate",
    "Ladder",
    "Start",
    "candidate_fit",
]


@dataclass(frozen=True)
class Candidate:
    """One candidate model: which condition it holds.

    Attributes
    ----------
    name : str
    fault, eccentricity : bool
        Whether it holds a tooth fault, an eccentricity.
    gear : {'sun', 'ring'}
        The faulty tooth's gear (:data:`.unknowns.FAULT_LOSSES`).
    verdict : str
        The verdict it stands for (its name for the sun's candidates).
    """

    name: str
    fault: bool
    eccentricity: bool
    gear: str = "sun"
    verdict: str = ""

    def __post_init__(self) -> None:
        if not self.verdict:
            object.__setattr__(self, "verdict", self.name)

    def unknowns(self, mechanism, nuisance) -> tuple:
        """Its unknowns: the condition's, then the nuisance ones."""
        fault = (FAULT_LOSSES[self.gear],) if self.fault else ()
        ecc = tuple(mechanism.unknowns) if self.eccentricity else ()
        return (*fault, *ecc, *nuisance)


CANDIDATES = (
    Candidate("healthy", False, False),
    Candidate("localized fault", True, False),
    Candidate("eccentricity", False, True),
    Candidate("both", True, True),
)
"""The candidate models, in the order they are fitted."""

RING_CANDIDATES = (
    Candidate("ring fault", True, False, "ring", "localized fault"),
    Candidate("ring fault and eccentricity", True, True, "ring", "both"),
)
"""A ring tooth's fault, alone and beside an eccentricity (:mod:`.ring_candidates`)."""

PLANET_CANDIDATES = (
    Candidate("planet fault", True, False, "planet", "localized fault"),
    Candidate("planet fault and eccentricity", True, True, "planet", "both"),
)
"""A planet tooth's fault, fitted where the location chains name a planet
(:mod:`.planet_candidates`)."""

_BY_NAME = {c.name: c for c in (*CANDIDATES, *RING_CANDIDATES, *PLANET_CANDIDATES)}


@dataclass(frozen=True)
class Start:
    """One start of a candidate.

    Attributes
    ----------
    label : str
    tooth : int or None
        The fault tooth it fixes.
    values : dict
        Physical values to start from.
    relay : callable or None
        ``relay(values) -> values``: the start rebuilt from the candidate's first optimum.
    needs : tuple of str
        Effects (``fault``, ``eccentricity``) the first optimum must resolve (beyond 1.96
        standard deviations) for this start to mean anything: another tooth of an
        unresolved fault, or a turn of an unresolved eccentricity, is the same fit.
    """

    label: str
    tooth: int | None
    values: dict
    relay: Callable | None = None
    needs: tuple = ()


def candidate_fit(name, res, outcome, tooth, starts, seconds) -> CandidateFit:
    """A :class:`CandidateFit` from a fit's outcome (periodic or record residuals: the
    reported unknowns are those of ``res.estimation_problem``, the rest eliminated)."""
    problem = res.estimation_problem
    z = np.asarray(outcome.theta)
    theta = z[: problem.size]
    chi2 = float(outcome.residuals @ outcome.residuals)
    m = res.statistic_samples
    dof = problem.size + (1 if tooth is not None else 0)
    # in units of their known scale (noise and floor): inflated when the fit is worse, never
    # shrunk below it (a noise-free record's chi-square per degree of freedom is not a
    # licence for narrower intervals)
    variance = max(chi2 / max(m - dof, 1), 1.0)
    cov = corr = None
    std = {}
    if outcome.converged and problem.size:
        cov, _ = covariance(
            outcome.jacobian, variance, problem.scales(), spectrum=res.residual_spectrum(z)
        )
        std = {u: float(math.sqrt(cov[i, i])) for i, u in enumerate(problem.names)}
        corr = correlation(cov)
    rss = res.full_sum_of_squares(z)
    promised = math.nan
    if not outcome.converged and outcome.jacobian is not None and outcome.jacobian.size:
        step = np.linalg.lstsq(outcome.jacobian, -outcome.residuals, rcond=None)[0]
        promised = float(np.sum((outcome.residuals + outcome.jacobian @ step) ** 2))
    return CandidateFit(
        candidate=name,
        unknowns=problem.names,
        values=problem.values(theta),
        fault_tooth=tooth,
        converged=outcome.converged,
        message=outcome.message,
        rss=rss,
        chi_square=chi2,
        statistic_samples=m,
        n_samples=res.n_samples,
        residual_rms=math.sqrt(rss / res.n_samples),
        iterations=outcome.iterations,
        seconds=seconds,
        std=std,
        covariance=cov,
        correlation=corr,
        starts=tuple(starts),
        promised_chi_square=promised,
    )


class Ladder:
    """The candidates fitted one after another against one period average.

    Parameters
    ----------
    identifier : Identifier
        The gear set's prediction, symmetry, mechanism and settings.
    average : PeriodicAverage
    noise, floor : float
        Noise of one interval and the model's floor [rad/s].
    reference : dict
        Physical values to start from (the coarse search's).
    progress : callable, optional
        ``progress(candidate, iteration, cost)``.
    """

    def __init__(self, identifier, average, noise, floor, reference, progress=None):
        self.identifier = identifier
        self.average = average
        self.noise = float(noise)
        self.floor = float(floor)
        self.reference = dict(reference)
        self.progress = progress
        self.settings = identifier.settings
        self.prediction = identifier.prediction
        self.outcomes: dict = {}  # candidate -> (residuals, outcome) of its best start

    def residuals(self, unknowns, values) -> PeriodicResiduals:
        """The residuals of a problem with these unknowns, started at ``values``."""
        problem = EstimationProblem(self.prediction.model, self.identifier.ppr, unknowns, values)
        return PeriodicResiduals(problem, self.prediction, self.average, self.noise, self.floor)

    def _solve(self, name, res, values, limit: int | None = None):
        solver = self.settings.solver
        if limit is not None:
            solver = dataclasses.replace(
                solver, max_iterations=max(1, min(limit, solver.max_iterations))
            )
        report = None
        if self.progress is not None:
            report = lambda i, cost: self.progress(name, i, cost)  # noqa: E731
        return solve(res, res.problem.theta_of(values), solver, report)

    def run(self, name: str, starts: list[Start]) -> CandidateFit:
        """Fit a candidate's starts (module notes); its best converged start is its fit."""
        began = time.perf_counter()
        unknowns = _BY_NAME[name].unknowns(self.identifier.mechanism, self.settings.nuisance)
        outcome = None
        for first in (s for s in starts if s.values):  # the first the model is defined at
            res = self.residuals(unknowns, first.values)
            try:
                outcome = self._solve(name, res, first.values)
                break
            except ValueError:  # no stable orbit there
                continue
        if outcome is None:
            raise ValueError(f"the {name} fit has no start where the model has a stable orbit")
        starts = [first, *(s for s in starts if s is not first)]
        tried = [_tried(first, res, outcome, self.identifier.mechanism)]
        best = (res, outcome, first)
        first_values = res.problem.values(outcome.theta)
        iterations = outcome.iterations
        resolved = _resolved(
            candidate_fit(name, res, outcome, first.tooth, (), 0.0), self.identifier.mechanism
        )
        for start in starts[1:]:
            if not set(start.needs) <= resolved:
                continue
            values = start.values if start.relay is None else start.relay(first_values)
            res_k = self.residuals(unknowns, values)
            try:
                out_k = self._solve(name, res_k, values, self.settings.screening_iterations)
            except ValueError:
                continue  # no stable orbit at this start
            margin = 0.5 * CHI2_1_95
            if not out_k.converged and out_k.cost < best[1].cost + margin:
                more = self._solve(name, res_k, res_k.problem.values(out_k.theta))
                out_k = dataclasses.replace(more, iterations=more.iterations + out_k.iterations)
            iterations += out_k.iterations
            tried.append(_tried(start, res_k, out_k, self.identifier.mechanism))
            if out_k.converged and (not best[1].converged or out_k.cost < best[1].cost):
                best = (res_k, out_k, start)
        res, outcome, start = best
        self.outcomes[name] = (res, outcome)
        fit = candidate_fit(name, res, outcome, start.tooth, tried, time.perf_counter() - began)
        return dataclasses.replace(fit, iterations=iterations)

    # -- the ladder ----------------------------------------------------------------------
    def fit_all(self) -> tuple[dict, dict]:
        """Every candidate's fit, and notes for the report (scores, signatures)."""
        ident = self.identifier
        mech = ident.mechanism
        fits: dict = {}
        notes: dict = {}
        fits["healthy"] = self.run(
            "healthy", [Start("the scenario's operating point", None, self.reference)]
        )
        res_h, out_h = self.outcomes["healthy"]
        # teeth Z_s/N apart are one fault in the carrier IAS of identical, equally spaced
        # planets; an asymmetric carrier (position or mesh phase errors, unequal pins) tells
        # them apart, and fitting a tooth's stand-in there leaves a misfit the eccentricity
        # candidates absorb (docs/validation.md 10.7), so every tooth is scored
        zs = ident.model.params.gearset.sun_teeth
        teeth = range((ident.symmetry.tooth_shift or zs) if ident.carrier_symmetric else zs)
        scores = tooth_scores(res_h, out_h.theta, out_h.jacobian, teeth)
        notes["tooth_scores"] = {sc.tooth: sc.chi2_decrease for sc in scores}
        notes["loss_signatures"] = {sc.tooth: sc.signature for sc in scores}
        notes["healthy_jacobian"] = out_h.jacobian
        fits["localized fault"] = self.run(
            "localized fault", self._fault_starts(fits["healthy"], scores)
        )
        if mech.first_order:
            seeds = offset_seeds(
                res_h, out_h.theta, out_h.jacobian, self.settings.eccentricity_starts
            )
        else:
            seeds = eccentricity_seeds(
                res_h,
                out_h.theta,
                out_h.jacobian,
                ident.symmetry.planets,
                math.radians(ident.phase_period_deg),
                self.settings.eccentricity_starts,
            )
        notes["depth_square_signature"] = seeds.square_signature
        notes["offset_signatures"] = seeds.linear_signatures
        healthy = fits["healthy"].values
        starts = [
            Start(mech.label(size, ph), None, dict(healthy, **mech.values_of(size, ph)))
            for size, ph in seeds.starts
        ]
        fits["eccentricity"] = self.run("eccentricity", starts)
        fits["both"] = self.run("both", self._both_starts(fits, teeth, notes))
        severe = self._severe(fits, teeth, notes)
        if severe is not fits["localized fault"]:  # and 'both' again, from it
            fits["localized fault"] = severe
            fits["both"] = self.run("both", self._both_starts(fits, teeth, notes))
        return fits, notes

    def _severe(self, fits, teeth, notes) -> CandidateFit:
        """The fault fit, or a better one from a severe start (:mod:`.severe_faults`)."""
        fault = fits["localized fault"]
        others = (fits["eccentricity"], fits["both"])
        start, note = severe_fault_start(self, fault, fits["healthy"], teeth, Start, others=others)
        if note is not None:
            notes["severe_fault"] = note
        if start is None:
            return fault
        return the_better_fit(fault, self.run("localized fault", [start]))

    def _fault_starts(self, healthy, scores) -> list[Start]:
        top = scores[0].chi2_decrease
        chosen = [sc for sc in scores if sc.loss > 0 and sc.chi2_decrease >= 0.25 * top]
        chosen = chosen[: self.settings.fault_candidates] or scores[:1]
        return [
            Start(
                f"tooth {sc.tooth}",
                sc.tooth,
                dict(
                    healthy.values,
                    fault_tooth=float(sc.tooth),
                    stiffness_loss=min(max(sc.loss, 0.02), 0.9),
                ),
                relay=lambda v, t=sc.tooth: dict(v, fault_tooth=float(t)),
                needs=("fault",),
            )
            for sc in chosen
        ]

    def _both_starts(self, fits, teeth, notes) -> list[Start]:
        ident = self.identifier
        mech = ident.mechanism
        fault, ecc = fits["localized fault"], fits["eccentricity"]
        loss = min(max(fault.values["stiffness_loss"], 0.02), 0.9)
        options = [fault.fault_tooth]
        beside_starts = []
        if ecc.converged:
            res_e, out_e = self.outcomes["eccentricity"]
            beside = tooth_scores(res_e, out_e.theta, out_e.jacobian, teeth)
            notes["tooth_scores_beside_eccentricity"] = {
                sc.tooth: sc.chi2_decrease for sc in beside
            }
            top = beside[0].chi2_decrease
            for sc in beside[: self.settings.fault_candidates]:
                if sc.loss > 0 and sc.chi2_decrease >= 0.25 * top and sc.tooth not in options:
                    options.append(sc.tooth)
                    # its own start: a relay from a first optimum without a fault would move
                    # a zero loss to this tooth, and need a fault that optimum did not resolve
                    beside_starts.append(
                        Start(
                            f"tooth {sc.tooth} scored beside the eccentricity fit",
                            sc.tooth,
                            dict(
                                ecc.values,
                                fault_tooth=float(sc.tooth),
                                stiffness_loss=min(max(sc.loss, 0.02), 0.9),
                            ),
                        )
                    )
        size, phase = mech.size_and_phase(ecc.values)
        small = mech.small if size > 0.0 else 0.0  # zero: the eccentricity fit saw none
        size = min(max(size, small), mech.largest)
        tooth = fault.fault_tooth
        # the better nested optimum, the other effect small, is converged first: "both"
        # then holds either nested model, and every other start is relayed from its optimum
        from_fault = Start(
            "from the localized-fault fit",
            tooth,
            dict(fault.values, **mech.values_of(small, phase)),
        )
        from_ecc = Start(
            "from the eccentricity fit",
            tooth,
            dict(ecc.values, fault_tooth=float(tooth), stiffness_loss=0.0),
        )
        first, last = (from_fault, from_ecc)
        if ecc.converged and ecc.chi_square < fault.chi_square:
            first, last = from_ecc, from_fault
        combined = Start(
            f"tooth {tooth}, phase {math.degrees(phase):.0f} deg",
            tooth,
            dict(
                ecc.values,
                fault_tooth=float(tooth),
                stiffness_loss=loss,
                **mech.values_of(size, phase),
            ),
        )
        turns = ident.symmetry.planets if ident.symmetry.tooth_shift else 1
        turned = []
        for option in options:
            for j in range(turns):
                if j == 0 and (option == tooth or option in {b.tooth for b in beside_starts}):
                    continue
                turn = 2.0 * math.pi * j / turns
                turned.append(
                    Start(
                        f"tooth {option}, eccentricity turned by {math.degrees(turn):.0f} deg",
                        option,
                        {},
                        relay=_turned(mech, option, turn),
                        needs=("fault", "eccentricity") if j else ("fault",),
                    )
                )
        return [first, combined, *beside_starts, *turned, last]


def _resolved(fit: CandidateFit, mech) -> set:
    """The effects a converged fit resolves beyond 1.96 standard deviations."""
    out = set()
    if not fit.converged or fit.covariance is None:
        return out
    loss = fault_loss_of(fit.unknowns)
    std = fit.std.get(loss, math.inf)
    if loss is not None and math.isfinite(std):
        if fit.values[loss] > Z95 * std:
            out.add("fault")
    if mech.unknowns[0] in fit.unknowns:
        i, j = (fit.unknowns.index(n) for n in mech.unknowns)
        size, size_std, _, _ = depth_and_phase(
            *(fit.values[n] for n in mech.unknowns), fit.covariance[np.ix_([i, j], [i, j])]
        )
        if math.isfinite(size_std) and size > Z95 * size_std:
            out.add("eccentricity")
    return out


def _turned(mech, tooth, turn):
    """A relay: the first optimum with another tooth and the eccentricity turned by ``turn``."""

    def relay(values):
        size, phase = mech.size_and_phase(values)
        return dict(values, fault_tooth=float(tooth), **mech.values_of(size, phase + turn))

    return relay


def _tried(start, res, outcome, mech) -> dict:
    """What one start reached (for the report and the ambiguity)."""
    values = res.problem.values(outcome.theta)
    out = {
        "start": start.label,
        "tooth": start.tooth,
        "chi_square": float(outcome.residuals @ outcome.residuals),
        "converged": bool(outcome.converged),
        "iterations": int(outcome.iterations),
    }
    if mech.unknowns[0] in res.problem.names:
        size, phase = mech.size_and_phase(values)
        out.update(size=size * mech.report_scale, phase_deg=math.degrees(phase) % 360.0)
    loss = fault_loss_of(res.problem.names)
    if loss is not None:
        out["stiffness_loss"] = values[loss]
    return out
