"""A tooth nearly broken off: a start the linearised tooth screen cannot give.

The localized fault's starts come from the tooth screen (:func:`.starts.tooth_scores`): the
loss's direction at zero loss, scored against the healthy fit's residual. That is right while
the response is nearly linear in the loss. Where the tooth has lost nearly all of its
stiffness, its mesh goes slack while it is alone in contact (:mod:`planetias.model.
contact_floor`), and the response is no longer a multiple of the small-loss one: a sun tooth
of 0.99 on Table 1's set scored zero at its own tooth (teeth 0 and 6 first), and the fit from
there stopped at a loss of 0.21, 22,000 times the floor (measured, noise-free, tooth 9), where
0.97 was still found from the screen.

So where no candidate explains the recording, every tooth the screen scored is also tried at
:data:`SEVERE_LOSS`, nonlinearly: one prediction each at the healthy fit's operating
point and one at the scenario's (a severe fault pulls the healthy fit's load and damping far
off). The best of them starts one more fault fit, kept where it ends lower.
"""

from __future__ import annotations

import dataclasses
import math

__all__ = ["SEVERE_LOSS", "severe_fault_start", "the_better_fit"]

#: The loss the severe starts are tried at [-]: above the 0.9 to which the screen's starts
#: are clipped, below the bound of 1.
SEVERE_LOSS = 0.95

#: Each gear's loss and tooth parameters, and the word for its tooth.
_NAMES = {
    "sun": ("stiffness_loss", "fault_tooth", "tooth"),
    "ring": ("ring_fault_loss", "ring_fault_tooth", "ring tooth"),
    "planet": ("planet_fault_loss", "planet_fault_tooth", "tooth"),
}

#: The nuisance unknowns a severe fault pulls off in the healthy fit, taken from the scenario
#: for the second base.
_OPERATING_POINT = ("input_speed", "load_torque", "mesh_damping_ratio", "mesh_stiffness_factor")


def the_better_fit(fault, refit):
    """``refit`` (from a severe start) where it converged lower than ``fault``, with both
    fits' starts, iterations and time; else ``fault``."""
    if not (refit.converged and refit.chi_square < fault.chi_square):
        return fault
    return dataclasses.replace(
        refit,
        starts=(*fault.starts, *refit.starts),
        iterations=fault.iterations + refit.iterations,
        seconds=fault.seconds + refit.seconds,
    )


def severe_fault_start(ladder, fault, healthy, teeth, start_type, gear="sun", others=()):
    """A start of a gear's fault at :data:`SEVERE_LOSS`, or None, and a note.

    Parameters
    ----------
    ladder : Ladder
        Its ``residuals``, ``reference`` and settings.
    fault, healthy : CandidateFit
        The gear's fault fit and the healthy fit.
    teeth : iterable of int, or of (planet, tooth) for a planet
        The teeth to try (the screen's, with the members of each class the carrier parts).
    start_type : type
        :class:`.candidates.Start`.
    gear : {'sun', 'ring', 'planet'}
        Whose tooth (:data:`_NAMES`).
    others : iterable of CandidateFit or None
        The other candidates fitted: where one of them explains the recording (an
        eccentricity, say, which a fault alone cannot), nothing is tried.

    Returns
    -------
    (Start or None, str or None)
        None where the fault fit already explains the recording (no note), or where no
        severe start ends below it (the note says so).
    """
    threshold = ladder.settings.adequacy_threshold
    for fit in (fault, *others):
        if fit is not None and fit.converged and fit.chi_square <= threshold**2 * fit.dof:
            return None, None
    loss_name, tooth_name, word = _NAMES[gear]
    unknowns = fault.unknowns
    best = (math.inf, None, None)
    reference = {k: v for k, v in ladder.reference.items() if k in _OPERATING_POINT}
    scenario = {**healthy.values, **reference}
    bases = [healthy.values] + ([scenario] if scenario != healthy.values else [])
    for base in bases:
        for placed in teeth:
            planet, tooth = placed if gear == "planet" else (None, placed)
            values = dict(base, **{tooth_name: float(tooth), loss_name: SEVERE_LOSS})
            if planet is not None:
                values["planet_fault_planet"] = float(planet)
            res = ladder.residuals(unknowns, values)
            try:
                chi2 = res.chi_square(res.problem.theta_of(values))
            except ValueError:  # no stable orbit there
                continue
            if math.isfinite(chi2) and chi2 < best[0]:
                where = word if planet is None else f"planet {planet} {word}"
                best = (chi2, (where, tooth), values)
    chi2, placed, values = best
    if placed is None or chi2 >= fault.chi_square:
        return None, (
            f"no tooth at a loss of {SEVERE_LOSS:g} comes below the fault fit's chi-square "
            f"{fault.chi_square:.4g} (best {chi2:.4g})"
        )
    note = (
        f"the fault fit left chi-square {fault.chi_square:.4g} for {fault.dof} degrees of "
        f"freedom; {placed[0]} {placed[1]} at a loss of {SEVERE_LOSS:g} starts at "
        f"{chi2:.4g}, so it was fitted too (a tooth nearly broken off is outside the screen's "
        "linearisation)"
    )
    label = f"{placed[0]} {placed[1]} at a loss of {SEVERE_LOSS:g}"
    return start_type(label, placed[1], values), note
