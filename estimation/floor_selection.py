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

from .preparation import model_floor

__all__ = ["NESTED", "at_its_floor", "floor_matters", "simplest_at_its_floor"]

log = logging.getLogger(__name__)

NESTED = {
    "both": ("localized fault", "eccentricity"),
    "localized fault": ("healthy",),
    "eccentricity": ("healthy",),
}
"""The sun's candidates each candidate adds unknowns to."""


def simplest_at_its_floor(identifier, verdict, fits, average, noise, floor, notes) -> str:
    """The selected candidate, or a simpler one it adds unknowns to (:data:`NESTED`) that
    leaves no more than the floor at its own parameters (chi-square at most its degrees
    of freedom, :func:`at_its_floor`), where the floor matters (a nearly noise-free
    recording). There the residual is the simulator's own error, not noise, and the
    unknowns a larger candidate adds lower chi-square by fitting that error: a noise-free
    sun fault of 0.8 read ``both`` with a 2.8e-4 depth (chi-square 198.6 to 118.8 with the
    floor at 2.5e-6 rad/s), measured. The reason is put in ``notes``."""
    if not floor_matters(identifier, average, noise, floor):
        return verdict
    while True:
        simpler = []
        for name in NESTED.get(verdict, ()):
            fit = fits.get(name)
            if fit is None or not fit.converged:
                continue
            judged, own = at_its_floor(identifier, fit, average, noise, floor)
            if judged.chi_square <= fit.dof:
                simpler.append((judged.chi_square, name, own))
        if not simpler:
            return verdict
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


def floor_matters(identifier, average, noise, floor) -> bool:
    """The floor exceeds a hundredth of a phase mean's noise (periodic mode)."""
    per_phase = noise / math.sqrt(float(np.mean(average.counts)))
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
    weights = 1.0 / np.sqrt(noise**2 / average.counts + own**2)
    chi2 = float(np.sum((weights * (predicted - average.mean)) ** 2))
    log.info("floor at the selected model: %.3g rad/s rms (chi-square %.4g)", own, chi2)
    return dataclasses.replace(fit, chi_square=min(chi2, fit.chi_square)), own
