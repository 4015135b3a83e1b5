"""A planet tooth's fault, fitted over the planet's excitation period where it is suspected.

A planet tooth meets the sun and the ring once a planet turn relative to the carrier,
``Z_p`` mesh cycles (922.6 lines at 2500 PPR on Table 1's set, not a whole number): the
excitation repeats over ``lcm(Z_s, Z_p)`` cycles, 19,375 lines, 7.75 carrier turns, so a
10-turn record holds it 1.29 times. The candidate ``planet fault``
(:data:`.candidates.PLANET_CANDIDATES`) is fitted against the record's average over that
period (a phase holds one or two intervals), with a model whose excitation holds the planet's
fault (``fault_locations=("planet",)``) and its exact collocation sensitivities, and compared
with the sun's candidates on the same observation (their prediction repeated, as for the ring:
:func:`.ring_candidates.sun_fits_over`).

The fault alone repeats over one planet period, so its fits are computed there and read at
every line of the long period (:mod:`.period_prediction`: 0.3 s for the IAS, 0.4 s with a
Jacobian of six directions, against 7 s and 10 s on the long period's lines); beside an
eccentricity the long period's line grid is needed, 31 sun periods of work. The candidate is
fitted only where the record says a planet-periodic signal is there (:func:`scatter_excess`:
intervals a sun period apart differ by more than intervals a planet period apart). Such a
signal is also why the sun's noise estimate is too large on a planet fault (4.25e-3 against
2.84e-3 rad/s over the planet's period for a 0.27 loss at 0.002 rad/s and 10 ns, where the
encoder's artefacts alone give 2.8e-3), and why the sun's candidates read it ``healthy``.

A record shorter than the planet's period and a hundred lines (the shipped scenarios' 5
turns) cannot be tested that way: its own lines are averaged over the period (the phases it
does not reach weigh nothing), the noise is the sun period's scatter (an upper bound, which
holds the planet's signal), and planet 0's linearised tooth scores against the healthy fit
stand in for the test (:func:`.ring_candidates.cannot_win`, as for the ring). The healthy
fit's residual and Jacobian there are the sun's prediction repeated
(:class:`.period_prediction.RepeatedPrediction`).

The noise is the scatter of the phases that hold two intervals. On identical, equally spaced
planets the carrier cannot tell which planet is faulty (planet ``i``'s tooth ``t`` is planet
0's, seen ``psi_i`` later); there planet 0's teeth are scored and fitted, and the planet is
reported as not identifiable.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from planetias.model.fault_timing import excitation_lines

from .beside_starts import beside_starts
from .candidates import Ladder, Start
from .fit import PeriodicResiduals
from .period_prediction import RepeatedPrediction
from .reporting import condition_estimates
from .result import CandidateFit, Estimate
from .ring_candidates import cannot_win, criterion_of, sun_fits_over
from .selection import compare
from .severe_faults import severe_fault_start, the_better_fit
from .starts import tooth_scores

__all__ = [
    "PlanetLadder",
    "PlanetOutcome",
    "paired_scatter_noise",
    "planet_estimates",
    "planet_outcome",
    "scatter_excess",
]


def paired_scatter_noise(data, average) -> float | None:
    """RMS noise of one interval from the phases of ``average`` that hold two or more
    intervals [rad/s] (median absolute deviation about their means); None with fewer than
    100 such intervals."""
    phase = np.mod(data.end_line, average.lines)
    counts = average.counts[phase]
    repeated = counts >= 2
    if np.count_nonzero(repeated) < 100:
        return None
    deviation = (data.speed - average.mean[phase])[repeated]
    c = counts[repeated]
    return 1.4826 * float(np.median(np.abs(deviation) * np.sqrt(c / (c - 1.0))))


MIN_PLANET_TURNS = 2
"""Planet turns relative to the carrier a record must hold for the planet's candidate: each
tooth meets the sun and the ring twice [-]."""


class PlanetLadder(Ladder):
    """The planet's candidate against the planet period's average (module notes).

    Parameters
    ----------
    identifier : Identifier
    data : MeasuredIAS
        The record, aligned and without its drift as the sun's candidates saw it.
    noise, floor : float
        Noise of one interval (the sun period's scatter) and the model's floor [rad/s].
    """

    def __init__(self, identifier, data, noise, floor, progress=None):
        g = identifier.model.params.gearset
        self.lines = excitation_lines(g, identifier.ppr, sun=True, planet=True)
        turn = identifier.ppr * g.planet_teeth / g.ring_teeth  # a planet turn [lines]
        if data.size < MIN_PLANET_TURNS * turn:
            raise ValueError(
                f"the record's {data.size} intervals hold fewer than {MIN_PLANET_TURNS} of the "
                f"planet's turns relative to the carrier ({turn:.6g} lines each)"
            )
        average = data.periodic_average(self.lines, partial=True)
        paired = paired_scatter_noise(data, average)
        # a record shorter than the planet's period: the sun period's scatter, which holds
        # a planet's fault as noise, is all there is (an upper bound: conservative intervals)
        self.noise_source = "the sun period's scatter" if paired is None else "paired phases"
        if paired is not None:
            noise = min(noise, max(paired, 1e-12 * float(np.mean(data.speed))))
        super().__init__(identifier, average, noise, floor, {}, progress)
        self.prediction = identifier.gear_prediction("planet")
        self.planets = 1 if identifier.carrier_symmetric else int(g.planets)
        self.severe_note = None  # the severe starts' (:mod:`.severe_faults`), after fit()
        # (healthy fit, its residuals object, theta, residual, Jacobian) the scores start from
        self._base = None

    def scores(self, healthy, planets=None) -> list:
        """Every ``(planet, tooth score)`` of ``planets`` (default: every planet told
        apart) against ``healthy``'s residual, the largest linearised chi-square gain first
        (:func:`.starts.tooth_scores`)."""
        g = self.identifier.model.params.gearset
        if self._base is None or self._base[0] is not healthy:
            res = self.residuals(healthy.unknowns, healthy.values)
            theta = res.problem.theta_of(healthy.values)
            # a healthy orbit repeats every sun period: its residual and Jacobian are the
            # sun's prediction repeated (the planet period's grid is for the teeth alone)
            repeated = PeriodicResiduals(
                res.problem,
                RepeatedPrediction(self.identifier.prediction, self.lines),
                self.average,
                self.noise,
                self.floor,
            )
            base = (repeated.residuals(theta), repeated.jacobian(theta))
            self._base = (healthy, res, theta, *base)
        _, res, theta, residual, jacobian = self._base
        scores = []
        teeth = range(g.planet_teeth)
        for planet in range(self.planets) if planets is None else planets:
            for sc in tooth_scores(res, theta, jacobian, teeth, "planet", planet, residual):
                scores.append((planet, sc))
        return sorted(scores, key=lambda item: -item[1].chi2_decrease)

    def fit(self, healthy, others=(), scores=None) -> tuple:
        """The planet fault's fit from ``healthy``'s values, and every (planet, tooth) score
        (:meth:`scores`, computed unless given); ``others``, the sun's candidates over the
        planet's period, decide whether the severe starts are tried
        (:mod:`.severe_faults`)."""
        g = self.identifier.model.params.gearset
        scores = self.scores(healthy) if scores is None else scores
        top = scores[0][1].chi2_decrease
        chosen = [(i, sc) for i, sc in scores if sc.loss > 0 and sc.chi2_decrease >= 0.25 * top]
        chosen = chosen[: self.settings.fault_candidates] or scores[:1]
        starts = [
            Start(
                f"planet {i} tooth {sc.tooth}",
                sc.tooth,
                dict(
                    healthy.values,
                    planet_fault_tooth=float(sc.tooth),
                    planet_fault_planet=float(i),
                    planet_fault_loss=min(max(sc.loss, 0.02), 0.9),
                ),
            )
            for i, sc in chosen
        ]
        fault = self.run("planet fault", starts)
        placements = [(i, t) for i in range(self.planets) for t in range(g.planet_teeth)]
        start, note = severe_fault_start(
            self, fault, healthy, placements, Start, "planet", others=others
        )
        self.severe_note = note
        if start is not None:
            fault = the_better_fit(fault, self.run("planet fault", [start]))
        return fault, scores

    def fit_beside(self, fault, ecc) -> CandidateFit:
        """The planet fault beside the eccentricity: from each fit with the other's effect,
        on the eccentricity's phase branch that pairs with the fault's planet
        (:func:`.beside_starts.beside_starts`)."""
        placed = {
            k: fault.values[k]
            for k in ("planet_fault_tooth", "planet_fault_planet", "planet_fault_loss")
        }
        placed["planet_fault_loss"] = min(max(placed["planet_fault_loss"], 0.02), 0.9)
        starts = beside_starts(self, fault, ecc, placed, representative=self.planets == 1)
        return self.run("planet fault and eccentricity", starts)


@dataclasses.dataclass(frozen=True)
class PlanetOutcome:
    """The planet's candidates of one identification.

    Attributes
    ----------
    fits : dict of str -> CandidateFit
        ``planet fault`` and, where fitted, ``planet fault and eccentricity``.
    rescored : dict of str -> CandidateFit
        The sun's candidates over the planet's period.
    verdict : str
        The selected candidate's name (a sun's or a planet's).
    evidence : tuple of Evidence
    planet : int or None
        The faulty planet (None: the carrier cannot tell).
    ladder : PlanetLadder
        Its average, noise and prediction over the planet's period.
    """

    fits: dict
    rescored: dict
    verdict: str
    evidence: tuple
    planet: int | None
    ladder: PlanetLadder

    @property
    def selected(self) -> bool:
        """Whether a planet candidate is the selected one."""
        return self.verdict in self.fits

    @property
    def fit(self) -> CandidateFit:
        """The selected planet candidate, else the planet fault's fit."""
        return self.fits.get(self.verdict, self.fits["planet fault"])


def scatter_excess(data, lines: int, sun_lines: int) -> tuple[float, float]:
    """Whether the record holds a signal periodic over the planet's period of ``lines``
    and not over the sun's of ``sun_lines``: ``(ratio, threshold)``.

    The differences of intervals one sun period apart hold such a signal, those one planet
    period apart (a whole number of sun periods) do not; everything else (the noise, a
    sun-periodic signal, a ring's or the encoder's pattern, whose lags of a quarter and three
    quarters of a turn are alike) is alike in both. ``ratio`` is their rms ratio over the
    same intervals (not a median: a tooth's fault is sparse, and a median does not see a
    pulse in a few per cent of the intervals), ``threshold`` four standard deviations of it
    above 1 (``sqrt(1 / (2 m))`` each for ``m`` differences of Gaussian noise, added). NaN
    where the record does not hold a planet period and a hundred intervals more.
    """
    speed, line = np.asarray(data.speed), np.asarray(data.end_line)
    if lines % sun_lines:
        raise ValueError(f"{lines} lines are not whole sun periods of {sun_lines}")

    def ahead_of(lag):  # index of the interval ``lag`` lines on (-1: not in the record)
        at = np.minimum(np.searchsorted(line, line + lag), line.size - 1)
        return np.where(line[at] == line + lag, at, -1)

    planet_ahead, sun_ahead = ahead_of(lines), ahead_of(sun_lines)
    first = np.flatnonzero((planet_ahead >= 0) & (sun_ahead >= 0))
    if first.size < 100:
        return math.nan, math.inf
    ahead, near = planet_ahead[first], sun_ahead[first]
    sun = float(np.sqrt(np.mean((speed[first] - speed[near]) ** 2)))
    planet = float(np.sqrt(np.mean((speed[first] - speed[ahead]) ** 2)))
    threshold = 1.0 + 4.0 / math.sqrt(first.size)
    if planet <= 0.0:
        return (math.inf if sun > 0.0 else 1.0), threshold
    return sun / planet, threshold


def planet_outcome(identifier, data, fits: dict, noise: float, floor: float, notes: dict):
    """The planet's candidate beside the sun's ``fits`` of the record ``data`` (aligned and
    without its drift), or None with the reason in ``notes['planet_candidates']``."""
    g = identifier.model.params.gearset
    try:
        lines = excitation_lines(g, identifier.ppr, sun=True, planet=True)
    except ValueError as error:
        notes["planet_candidates"] = f"not fitted: {error}"
        return None
    ratio, threshold = scatter_excess(data, lines, identifier.lines)
    short = math.isnan(ratio)  # no planet period and a hundred intervals: no such test
    if not short and not ratio > threshold:
        notes["planet_candidates"] = (
            f"not fitted: intervals a sun period apart differ {ratio:.4g} times as much as "
            f"intervals a planet period ({lines} lines) apart (a planet's fault would raise it "
            f"above {threshold:.4g})"
        )
        return None
    try:  # its noise, or the planet period's grid, may not be had (said, not raised)
        ladder = PlanetLadder(identifier, data, noise, floor)
    except ValueError as error:
        notes["planet_candidates"] = f"not fitted: {error}"
        return None
    sun = {k: fits[k] for k in ("healthy", "localized fault", "eccentricity", "both") if k in fits}
    rescored = sun_fits_over(identifier, sun, ladder.average, ladder.noise, ladder.floor)
    if not rescored["healthy"].converged:  # its start
        notes["planet_candidates"] = "not fitted: the healthy fit did not converge"
        return None
    scores = None
    if short:  # not tested for a planet-periodic signal: planet 0's teeth scored instead
        # (a carrier's position errors of a few hundredths of a degree barely part a tooth
        # of planet 0 from the same tooth of another planet: a third of the work)
        scores = ladder.scores(rescored["healthy"], planets=(0,))
        gain = scores[0][1].chi2_decrease
        if cannot_win(rescored, {"healthy": gain}, identifier.settings.criterion):
            notes["planet_candidates"] = (
                f"not fitted: the record's {data.size} lines are too few to test for a "
                f"planet-periodic signal (a planet period of {lines} and 100 more), and the "
                f"best planet tooth would lower chi-square by {gain:.4g} (linearised), too "
                "little for a planet's fault to beat the sun's candidates"
            )
            return None
        if ladder.planets > 1:  # every planet's teeth for the starts
            others = ladder.scores(rescored["healthy"], planets=range(1, ladder.planets))
            scores = sorted(scores + others, key=lambda item: -item[1].chi2_decrease)
    fit, _ = ladder.fit(rescored["healthy"], rescored.values(), scores)
    if ladder.severe_note is not None:
        notes["severe_planet_fault"] = ladder.severe_note
    fits = {"planet fault": fit}
    criterion = identifier.settings.criterion
    ecc = rescored.get("eccentricity")
    if fit.converged and ecc is not None and ecc.converged:
        healthy = criterion_of(rescored["healthy"], criterion)
        if criterion_of(fit, criterion) < healthy and criterion_of(ecc, criterion) < healthy:
            fits["planet fault and eccentricity"] = ladder.fit_beside(fit, ecc)
    verdict, evidence = compare({**rescored, **fits}, criterion)
    chosen = fits.get(verdict, fit)
    planet = None if ladder.planets == 1 else round(chosen.values["planet_fault_planet"])
    notes["gears_fitted"] = (*notes.get("gears_fitted", ("sun",)), "planet")
    notes["planet_candidates"] = (
        f"fitted over the planet's period of {lines} lines (intervals a sun period apart "
        f"differ {ratio:.4g} times as much as a planet period apart)"
        if not short
        else f"fitted over the record's {data.size} lines of the planet's period of {lines} "
        f"(too short to test for a planet-periodic signal first), with the noise of "
        f"{ladder.noise_source}"
    )
    return PlanetOutcome(fits, rescored, verdict, evidence, planet, ladder)


def planet_estimates(identifier, planet: PlanetOutcome, notes: dict) -> dict:
    """The estimates where the planet's candidate is selected (``notes['fault_planet']`` set
    to the planet, None where the carrier cannot tell)."""
    fit = planet.fit
    notes["fault_planet"] = planet.planet
    which = (
        "on identical, equally spaced planets the carrier cannot tell which planet: the "
        "tooth is counted on whichever planet it is"
        if planet.planet is None
        else f"on planet {planet.planet}"
    )
    tooth = Estimate(
        "fault_tooth",
        int(fit.fault_tooth),
        None,
        None,
        "tooth",
        True,
        f"planet tooth {int(fit.fault_tooth)}, {which}",
    )
    view = dict(planet.rescored)
    view["localized fault"] = planet.fits["planet fault"]
    if "planet fault and eccentricity" in planet.fits:
        view["both"] = planet.fits["planet fault and eccentricity"]
    verdict = "both" if planet.verdict == "planet fault and eccentricity" else "localized fault"
    out = condition_estimates(identifier, verdict, view, notes)
    out["fault_tooth"] = tooth
    return out
