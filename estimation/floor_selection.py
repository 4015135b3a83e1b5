"""What a nearly noise-free recording is judged against: the simulator's own floor.

A recording without noise holds, beside the gearbox, the error of the simulator that made it
(CVODES or IDAS at the scenario's tolerances, the line crossings' interpolation): a few 1e-7
to a few 1e-6 rad/s on the paper's set, larger where a fault's stiffness drops sharply. The
identifier measures that floor once, at the healthy reference
(:func:`.preparation.model_floor`); where it exceeds a hundredth of a phase mean's noise, the
selected candidate is judged at the floor of its own parameters (:func:`at_its_floor`), and a
larger candidate is not preferred to a simpler one that already fits to that floor
(:func:`simplest_at_its_floor`).
"""

from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np

from planetias.model.dynamics import PARAMETER_NAMES

from .candidates import CANDIDATES
from .preparation import model_floor

__all__ = [
    "at_its_floor",
    "floor_matters",
    "kept_at_the_floor",
    "nested_in",
    "simplest_at_its_floor",
]

log = logging.getLogger(__name__)


def nested_in(name: str) -> tuple[str, ...]:
    """The sun's candidates (:data:`.candidates.CANDIDATES`) that ``name`` adds one
    condition to: ``both`` adds the eccentricity to ``localized fault`` and the fault to
    ``eccentricity``; each of those adds one to ``healthy``."""
    held = {c.name: (c.fault, c.eccentricity) for c in CANDIDATES}
    if name not in held:
        return ()
    fault, eccentricity = held[name]
    return tuple(
        other
        for other, (f, e) in held.items()
        if f <= fault and e <= eccentricity and (fault + eccentricity) - (f + e) == 1
    )


def simplest_at_its_floor(identifier, verdict, fits, average, noise, floor, notes):
    """The selected candidate, or a simpler one it adds unknowns to (:func:`nested_in`)
    that leaves no more than the floor at its own parameters (chi-square at most its
    degrees of freedom, :func:`at_its_floor`), where the floor matters (a nearly noise-free
    recording). There the residual is the simulator's own error, not noise, and the
    unknowns a larger candidate adds lower chi-square by fitting that error: a noise-free
    sun fault of 0.8 read ``both`` with a 2.8e-4 depth (chi-square 198.6 to 118.8 with the
    floor at 2.5e-6 rad/s), measured. The reason is put in ``notes``.

    Returns
    -------
    (verdict, judged) : (str, dict)
        The candidate kept, and :func:`at_its_floor`'s ``(fit, floor)`` of every candidate
        judged on the way (each a simulation: the caller reuses them).
    """
    judged: dict = {}
    if not floor_matters(identifier, average, noise, floor):
        return verdict, judged
    while True:
        simpler = []
        for name in nested_in(verdict):
            fit = fits.get(name)
            if fit is None or not fit.converged:
                continue
            if name not in judged:
                judged[name] = at_its_floor(identifier, fit, average, noise, floor)
            at_floor, own = judged[name]
            if at_floor.chi_square <= fit.dof:
                simpler.append((at_floor.chi_square, name, own))
        if not simpler:
            return verdict, judged
        chi2, name, own = min(simpler)
        notes["floor_selection"] = (
            f"{name} kept over {verdict}: on this nearly noise-free recording the "
            f"{name} model leaves chi-square {chi2:.4g} for {fits[name].dof} degrees of "
            f"freedom against the simulator's floor at its own parameters ({own:.3g} "
            f"rad/s rms), so what {verdict}'s further unknowns lower (to "
            f"{fits[verdict].chi_square:.4g} against the nominal floor) is that floor's "
            "error, not the gearbox's"
        )
        log.info("%s", notes["floor_selection"])
        verdict = name


def kept_at_the_floor(evidence, criterion_best: str, kept: str) -> tuple:
    """The evidence with its words mended where :func:`simplest_at_its_floor` kept ``kept``
    over the criterion's best ``criterion_best``: that one no longer reads ``selected``
    beside a verdict it is not (the numbers stay as the criterion gave them)."""
    if kept == criterion_best:
        return tuple(evidence)
    words = {
        criterion_best: f"lowest criterion, not kept: {kept} fits to the simulator's floor "
        "(identification_notes.floor_selection)",
        kept: f"kept over {criterion_best}: it fits to the simulator's floor",
    }
    return tuple(
        dataclasses.replace(e, strength=words[e.candidate]) if e.candidate in words else e
        for e in evidence
    )


def floor_matters(identifier, average, noise, floor) -> bool:
    """The floor exceeds a hundredth of a phase mean's noise (periodic mode)."""
    per_phase = noise / math.sqrt(average.periods)
    return identifier.settings.mode == "periodic" and floor > 0.01 * per_phase


def at_its_floor(identifier, fit, average, noise, floor):
    """The selected fit with its chi-square against the floor at its own parameters,
    where the floor matters (it exceeds a hundredth of a phase mean's noise: a nearly
    noise-free recording). A fault's sharp stiffness drop makes the simulator's record
    less accurate than at the healthy reference the identifier measured its floor at
    (the record's own error is what a noise-free residual holds), so the adequacy of a
    noise-free fit is judged at the floor of what it found. Periodic mode only."""
    if not floor_matters(identifier, average, noise, floor):
        return fit, floor
    p = np.array([fit.values[n] for n in PARAMETER_NAMES])
    own = max(floor, model_floor(identifier.prediction, identifier.simulation, p))
    predicted = identifier._curves(fit, average)["predicted"]
    weights = average.weights(noise, own)
    chi2 = float(np.sum((weights * (predicted - average.mean)) ** 2))
    log.info("floor at the selected model: %.3g rad/s rms (chi-square %.4g)", own, chi2)
    return dataclasses.replace(fit, chi_square=min(chi2, fit.chi_square)), own
