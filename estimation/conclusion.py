"""After the fits: is an effect resolved, do the nested fits hold, does the best one fit at all."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .eccentricity_mechanism import eccentricity_pair
from .result import Adequacy, CandidateFit
from .uncertainty import Z95, depth_and_phase

__all__ = ["adequacy", "refine_nested", "resolved"]


def resolved(fit: CandidateFit, effect: str) -> bool:
    """Whether ``fit``'s estimate of an effect (``stiffness_loss`` or ``eccentricity``, the
    depth or the offset) stands out of zero (beyond 1.96 sigma)."""
    if not fit.converged or fit.covariance is None:
        return True  # nothing to say it does not: leave the fit as it is
    if effect == "stiffness_loss":
        std = fit.std.get("stiffness_loss", math.inf)
        return math.isfinite(std) and fit.values["stiffness_loss"] > Z95 * std
    pair = eccentricity_pair(fit.unknowns)
    if pair is None:
        raise ValueError(f"the {fit.candidate} fit has no eccentricity to resolve")
    i, j = (fit.unknowns.index(n) for n in pair)
    depth, depth_std, _, _ = depth_and_phase(
        fit.values[pair[0]], fit.values[pair[1]], fit.covariance[np.ix_([i, j], [i, j])]
    )
    return math.isfinite(depth_std) and depth > Z95 * depth_std


def refine_nested(fits, start, run, warm) -> None:
    """Restart a nested candidate from a larger one whose extra effect is not resolved.

    A larger candidate holds the nested one (its extra effect at zero), so the nested
    fit can be no better than the larger one's optimum with that effect removed. Where
    the larger fit ends lower with its extra effect consistent with zero, the nested fit
    stopped short (near the numerical floor of a noise-free record the cost resolves
    only a few units of chi-square), and model selection would pay the larger model for
    nothing: a noise-free eccentric record read "both" with a loss of 0.0000 (measured,
    December 2026). The nested candidate is fitted again from the larger one's values;
    the better of its two fits is kept.
    """
    pairs = (
        ("both", "eccentricity", "stiffness_loss"),
        ("both", "localized fault", "eccentricity"),
        ("localized fault", "healthy", "stiffness_loss"),
        ("eccentricity", "healthy", "eccentricity"),
    )
    for larger, nested, effect in pairs:
        big, small = fits[larger], fits[nested]
        if not big.converged or big.chi_square >= small.chi_square - 1.0:
            continue
        if resolved(big, effect):
            continue
        values = dict(big.values)
        if effect == "stiffness_loss":
            values.update(stiffness_loss=0.0, fault_tooth=0.0)
        else:
            values.update(dict.fromkeys(eccentricity_pair(big.unknowns), 0.0))
        if small.fault_tooth is not None:
            values["fault_tooth"] = float(small.fault_tooth)
        label = f"from the {larger} fit without its {effect.replace('_', ' ')}"
        first = small
        run(
            nested,
            [start(label, small.unknowns, values, {}, warm)],
            lambda i, tooth_k=small.fault_tooth: tooth_k,
        )
        again = fits[nested]
        if again.chi_square >= first.chi_square:
            fits[nested] = first
        else:
            fits[nested] = dataclasses.replace(
                again,
                iterations=again.iterations + first.iterations,
                seconds=again.seconds + first.seconds,
                starts=first.starts + again.starts,
            )


def adequacy(fit: CandidateFit, quality, floor: float, threshold: float) -> Adequacy:
    """Whether ``fit`` explains the recording: its residual against the noise.

    ``residual_over_noise = sqrt(chi2 / dof)`` with the residuals in units of the noise
    measured from the recording (period scatter) and the prediction's numerical floor;
    adequate up to ``settings.adequacy_threshold``.
    """
    ratio = math.sqrt(fit.chi_square / fit.dof)
    threshold = float(threshold)
    ok = bool(ratio <= threshold)
    if ok:
        message = (
            f"the {fit.candidate} model leaves residuals {ratio:.3g} times the noise "
            f"(adequate up to {threshold:g})"
        )
    else:
        message = (
            f"no candidate explains the recording: the best-fitting one ({fit.candidate}) "
            f"leaves residuals {ratio:.3g} times the noise (adequate up to {threshold:g}); "
            "check the scenario's gear data (tooth counts, face width, masses, shafts), "
            "the operating point (speed, load) and the torque balance against the gearbox "
            "recorded; the numbers reported are that fit's last iterate, not estimates"
        )
    return Adequacy(
        residual_over_noise=ratio,
        threshold=threshold,
        adequate=ok,
        chi_square=fit.chi_square,
        dof=fit.dof,
        noise_rms=quality.noise_rms,
        model_floor=floor,
        message=message,
    )
