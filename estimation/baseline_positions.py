"""The planets' position errors as a baseline's values: their coordinate, prior and bounds.

A bore's position is not known to a factor of anything: it is known to a tolerance about
its nominal angle, and it may be zero. So where the other values a baseline tunes are
carried as the logarithm of their ratio to the scenario's, a planet's position error
(:mod:`planetias.model.planet_positions`; planets ``1..N-1``, planet 0 the reference) is
carried additively, ``delta = delta_scenario + u * scale`` with ``scale =``
:data:`POSITION_PRIOR_STD` ``/ prior_std``: the coordinate ``u`` then has the same prior as
every log-ratio, ``N(0, prior_std^2)``, which puts the scenario's error known to
:data:`POSITION_PRIOR_STD` (one standard deviation) and lets the selection's rules
(:mod:`.baseline_selection`) read it as they read the others: told when its posterior
standard deviation is at most ``identified_std / prior_std`` of the prior's.

Its standard deviation is reported in radians (:attr:`.baseline_result.TunedValue.additive`),
and the tuned values' covariance holds the error itself, not a log-ratio.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from planetias.model.planet_positions import is_position_error, position_planet

from .uncertainty import CHI2_1_95

__all__ = [
    "MIRROR_DISTANCE",
    "POSITION_BOUND",
    "POSITION_PRIOR_STD",
    "describe_std",
    "held_unless_required",
    "position_branches",
    "position_scale",
    "relabellings",
]

POSITION_PRIOR_STD = math.radians(0.1)
"""A bore's position known to 0.1 deg about the scenario's, one standard deviation [rad]
(68 um at the paper's 39 mm carrier radius; carrier bores are machined to a few hundredths
of a degree, so the scenario's nominal positions are well inside it)."""

POSITION_BOUND = math.radians(1.0)
"""The most a fit may move a planet from the scenario's position [rad]: ten prior standard
deviations, and a bore 0.7 mm off at 39 mm, which no carrier that assembles has."""


def position_scale(prior_std: float) -> float:
    """Radians per unit of the coordinate (module notes) [rad]."""
    return POSITION_PRIOR_STD / float(prior_std)


def describe_std(std_coordinate: float, prior_std: float) -> str:
    """A coordinate's standard deviation as a position's, in degrees (for a report)."""
    if not math.isfinite(std_coordinate):
        return "nothing"
    return f"+-{math.degrees(std_coordinate * position_scale(prior_std)):.3g} deg"


def relabellings(errors, fitted: tuple) -> list[tuple[float, ...]]:
    """The planets' ``errors`` [rad] given to the planets in every other order, re-referred
    to planet 0 (``e'_i = e_p(i) - e_p(0) + e_0``: a common turn is the encoder's offset),
    distinct and differing in the ``fitted`` planets. All ``N!`` orders up to four planets,
    the turns and swaps of two beyond."""
    n = len(errors)
    if n <= 4:
        orders = list(itertools.permutations(range(n)))
    else:
        turns = [tuple((i + k) % n for i in range(n)) for k in range(n)]
        swaps = []
        for a, b in itertools.combinations(range(n), 2):
            order = list(range(n))
            order[a], order[b] = b, a
            swaps.append(tuple(order))
        orders = turns + swaps
    seen, out = {tuple(errors)}, []
    for order in orders:
        moved = tuple(errors[order[i]] - errors[order[0]] + errors[0] for i in range(n))
        key = tuple(round(v, 15) for v in moved)
        if key in seen or all(abs(moved[i] - errors[i]) < 1e-15 for i in fitted):
            continue
        seen.add(key)
        out.append(moved)
    return out


def position_branches(fitter, fitted, theta, records, chi_square: float) -> list[dict]:
    """The other labellings of the fitted position errors that fit the recordings within
    :data:`.uncertainty.CHI2_1_95` of chi-square (every other value as fitted).

    On identical planets whose meshes share their nominal phase the carrier's IAS of a
    healthy gearbox depends on the set of the planets' mesh phases, not on which planet has
    which (a tooth fault or the sun's offset tells them apart later): such a labelling fits
    as well, and the planets' errors are told only as a set. Returns, best first, each
    branch's errors [deg] and chi-square difference.
    """
    planets = fitter.parameters.gearset.planets
    names = [n for n in fitted if is_position_error(n)]
    if not names:
        return []
    values = fitter._unpack(fitted, theta, records)
    params = fitter.parameters_at(values)
    errors = params.gearset.position_errors
    index = {n: position_planet(n, planets) for n in names}
    scale = position_scale(fitter.settings.prior_std)
    out = []
    for moved in relabellings(errors, tuple(index.values())):
        if any(abs(moved[i] - fitter.scenario_value(n)) > POSITION_BOUND for n, i in index.items()):
            continue
        trial = np.array(theta, dtype=float)
        for j, name in enumerate(fitted):
            if name in index:
                trial[j] = (moved[index[name]] - fitter.scenario_value(name)) / scale
        r = fitter.residuals(fitted, trial, records)
        difference = float(r @ r) - chi_square
        if difference < CHI2_1_95:
            out.append(
                {
                    "errors_deg": [math.degrees(e) for e in moved],
                    "delta_chi_square": difference,
                }
            )
    fitter._unpack(fitted, theta, records)  # the records' operating points as fitted
    out.sort(key=lambda b: b["delta_chi_square"])
    return out


MIRROR_DISTANCE = 10.0
"""Within this many of their standard deviations of another order of the same errors, the
fitted errors are tested against the scenario's by a refit (:func:`held_unless_required`)
[-]. Across a mirror the chi-square is a double well, ``a d^2 + b d^4`` in the difference
``d``: a fit at ``z`` of its standard deviations off the mirror is ``z^2 / 4`` below it,
and its other order ``2 z`` away; so a well the 95 % point of two degrees of freedom (5.99)
could call real lies within ``2 sqrt(4 x 5.99) = 9.8`` of them."""


def held_unless_required(fitter, free, outcome, records, verdict, progress=None):
    """``(free, outcome, verdict)`` with the position errors held at the scenario's where the
    recordings do not require them.

    Where two orders of the same errors meet (a mirror: two planets' errors alike, or all
    of them at zero), the chi-square is even in their difference, and the standard deviation
    from its curvature says nothing about whether they differ: on gearbox A of the paper's
    set (no position errors) the fit put planets 1 and 2 at -0.0063 and +0.0063 deg, 2.6 of
    their standard deviations off zero, and a later eccentricity recording against it read
    ``inconclusive`` (2.09 times the noise). So where the fitted errors lie within
    :data:`MIRROR_DISTANCE` standard deviations of another order, every other value is
    fitted again with them at the scenario's; when that raises chi-square (the fit's whole
    objective) by less than the 95 % point of a chi-square of as many degrees of freedom
    (a likelihood-ratio test) they are held, with that reason. Elsewhere (their orders far
    apart) nothing is refitted.
    """
    from scipy.stats import chi2

    names = [n for n in free if is_position_error(n)]
    if not names:
        return free, outcome, verdict
    planets = fitter.parameters.gearset.planets
    values = fitter._unpack(free, outcome.theta, records)
    errors = fitter.parameters_at(values).gearset.planet_position_errors
    scale = position_scale(fitter.settings.prior_std)
    index = {n: position_planet(n, planets) for n in names}
    std = {n: verdict["std"][n] * scale for n in names}
    near = any(
        max(abs(moved[i] - errors[i]) / std[n] for n, i in index.items()) < MIRROR_DISTANCE
        for moved in relabellings(errors, tuple(index.values()))
    )
    if not near:
        return free, outcome, verdict
    others = tuple(n for n in free if n not in index)
    keep = [j for j, n in enumerate(free) if n not in index]
    start = np.concatenate([outcome.theta[keep], outcome.theta[len(free) :]])
    held = fitter._solve(others, start, records, progress, "without the planets' positions")
    rise = 2.0 * (held.cost - outcome.cost)
    needed = float(chi2.ppf(0.95, len(names)))
    fitter._unpack(free, outcome.theta, records)  # the operating points as fitted
    if not (held.converged and rise < needed):
        return free, outcome, verdict
    fitter._unpack(others, held.theta, records)
    verdict = fitter._classify(others, held.theta, records)
    for n in names:
        verdict["classes"][n] = "held"
        verdict["reasons"][n] = (
            f"not required: fitted within {MIRROR_DISTANCE:g} standard deviations of the "
            "same errors in another order (where the chi-square is even in their "
            f"difference), and holding them at the scenario's raises chi-square by only "
            f"{rise:.3g} (a change needs {needed:.3g} at 95 %)"
        )
    return others, held, verdict
