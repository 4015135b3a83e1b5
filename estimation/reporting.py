"""The estimates of the selected model in plain terms, and what the carrier IAS cannot tell.

With N identical, equally spaced planets and Z_s/N a whole number (7 for Table 1), turning
the sun by 360/N degrees brings every tooth onto the place of another and every planet onto
its neighbour's: the carrier feels the same set of meshes. So the carrier IAS of a fault on
tooth k with the eccentricity at phase p is exactly that of tooth k + Z_s/N with phase
p + 360/N (measured: 8e-11 rad/s rms apart, against 3.6e-3 for tooth k + Z_s/N at phase p).
From the carrier alone the eccentricity phase is therefore known only modulo 360/N degrees,
a lone fault's tooth only modulo Z_s/N, and a fault beside an eccentricity jointly: the pair
(tooth, phase) up to that common turn. The phase is reported in [0, 360/N) and the tooth as
the one that goes with it. A sensor on the sun or a planet, or a once-per-revolution mark of
the sun, would lift the ambiguity.
"""

from __future__ import annotations

import math

import numpy as np

from .result import Adequacy, Estimate, Symmetry
from .uncertainty import (
    Z95,
    depth_and_phase,
    depth_detection_limit,
    interval,
    linear_detection_limit,
)
from .unknowns import FAULT_LOSSES, NUISANCE_UNKNOWNS, UNITS, bounds_of, fault_loss_of

__all__ = ["adequacy", "canonical_fault_and_phase", "condition_estimates", "symmetry_of"]


def _reported_range(name: str) -> tuple[float, float]:
    """Where a nuisance estimate's interval is clipped: its physical bounds (none above for
    the speed and the load, whose search bounds are only relative to the start)."""
    if name in ("input_speed", "load_torque"):
        return 0.0, math.inf
    return bounds_of(name, 1.0, 0.0, math.inf)


def adequacy(fit, quality, floor: float, threshold: float) -> Adequacy:
    """Whether ``fit`` explains the recording: its residual against the noise.

    ``residual_over_noise = sqrt(chi2 / dof)`` with the residuals in units of the noise
    measured from the recording (period scatter) and the model's numerical floor;
    adequate up to ``threshold``.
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
        pattern = ""
        limits = [at for at in quality.noise_at_orders if at["limit"] == "fixed pattern"]
        if limits:
            at = limits[0]
            pattern = (
                f"the encoder's fixed line pattern at the gear orders "
                f"({at['pattern_rad_per_s']:.3g} rad/s at order {at['order']:g}, white noise "
                f"{at['white_rad_per_s']:.3g}) is not in the model and stays in the residual: "
                "calibrate the encoder before suspecting the scenario; then "
            )
        message = (
            f"no candidate explains the recording: the best-fitting one ({fit.candidate}) "
            f"leaves residuals {ratio:.3g} times the noise (adequate up to {threshold:g}); "
            f"{pattern}check the scenario against the gearbox recorded: its gear data (tooth "
            "counts, face width, masses and inertias, shafts), its damping and planet pin or "
            "bearing stiffness (tune them from healthy recordings of this gearbox), the operating "
            "point (speed, load) and the torque balance; the numbers reported are that fit's "
            "last iterate, not estimates"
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


def symmetry_of(gearset) -> Symmetry:
    """The tooth and phase equivalence of a gear set (see the module notes)."""
    n, zs = gearset.planets, gearset.sun_teeth
    if zs % n == 0:
        shift = zs // n
        period = 360.0 / n
        note = (
            f"the {n} planets are identical, equally spaced and mesh in phase (Zs/N = {shift}): "
            f"a fault on tooth k with the eccentricity at phase p gives the same carrier IAS "
            f"as tooth k+{shift} with phase p+{period:g} deg (the planets relabelled), so the "
            f"phase is identifiable only modulo {period:g} deg, a lone fault's tooth only "
            f"modulo {shift} teeth"
        )
        return Symmetry(n, shift, period, note)
    return Symmetry(
        n,
        None,
        360.0,
        f"Zs/N = {zs}/{n} is not a whole number: the planets mesh out of phase and the "
        "carrier IAS tells every tooth and phase apart",
    )


def canonical_fault_and_phase(tooth: int, phase_deg: float, symmetry: Symmetry, sun_teeth: int):
    """The equivalent (tooth, phase) with the phase in ``[0, period)`` [-], [deg]."""
    wrapped = phase_deg % 360.0
    if symmetry.tooth_shift is None:
        return tooth, wrapped
    turns = int(wrapped // symmetry.phase_period_deg)
    return (
        tooth - symmetry.tooth_shift * turns
    ) % sun_teeth, wrapped - turns * symmetry.phase_period_deg


def _equivalent_teeth(tooth: int, symmetry: Symmetry, sun_teeth: int) -> list[int]:
    if symmetry.tooth_shift is None:
        return [tooth]
    return sorted((tooth + symmetry.tooth_shift * j) % sun_teeth for j in range(symmetry.planets))


def _fitted(fits, name):
    fit = fits.get(name)
    return fit if fit is not None and fit.converged else None


def _loss(verdict, fits, notes) -> Estimate:
    sel = fits[verdict]
    name = fault_loss_of(sel.unknowns)
    if name is not None:
        value, std = sel.values[name], sel.std.get(name, math.inf)
        ok = math.isfinite(std)
        gear = next(g for g, n in FAULT_LOSSES.items() if n == name)
        tooth = "tooth's" if gear == "sun" else f"{gear} tooth's"
        return Estimate(
            "tooth_stiffness_loss",
            value,
            std,
            interval(value, std, 0.0, 1.0),
            "-",
            ok,
            f"fraction of the faulty {tooth} pair stiffness lost, from the "
            f"{sel.candidate!r} model"
            + ("" if ok else "; not identifiable: the Jacobian does not see it"),
        )
    wider = "localized fault" if verdict == "healthy" else "both"
    fault = _fitted(fits, wider)
    upper = math.nan
    wider_loss = None if fault is None else fault_loss_of(fault.unknowns)
    if wider_loss is not None and math.isfinite(fault.std.get(wider_loss, math.nan)):
        upper = max(fault.values[wider_loss], 0.0) + Z95 * fault.std[wider_loss]
    elif notes.get("loss_signatures"):
        best = max(notes["tooth_scores"], key=notes["tooth_scores"].get)
        upper = linear_detection_limit(
            notes["loss_signatures"][best], notes.get("healthy_jacobian")
        )
    return Estimate(
        "tooth_stiffness_loss",
        0.0,
        None,
        (0.0, min(upper, 1.0)),
        "-",
        True,
        f"no localized fault in the selected {verdict!r} model; the upper end of the interval "
        f"is the 95 % bound from the {wider!r} fit, the selected model with a fault added "
        "(the loss of a tooth that is not faulty is zero, and its position is not "
        "identifiable)",
    )


def _tooth(ident, verdict, fits, phase_deg) -> Estimate:
    sel = fits[verdict]
    sym = ident.symmetry
    zs = ident.model.params.gearset.sun_teeth
    if sel.fault_tooth is None:
        return Estimate(
            "fault_tooth",
            None,
            None,
            None,
            "tooth",
            False,
            "not identifiable: no tooth has lost stiffness (a tooth that is not faulty has no "
            "position to find)",
        )
    tooth = sel.fault_tooth
    if phase_deg is not None and sym.tooth_shift:
        tooth, _ = canonical_fault_and_phase(tooth, phase_deg, sym, zs)
        others = ", ".join(
            f"tooth {(tooth + sym.tooth_shift * j) % zs} with phase "
            f"+{j * sym.phase_period_deg:g} deg"
            for j in range(1, sym.planets)
        )
        note = f"sun tooth {tooth} with the eccentricity phase reported; equivalently {others}"
    elif phase_deg is not None:
        note = f"sun tooth {tooth}"
    else:
        teeth = _equivalent_teeth(tooth, sym, zs)
        note = f"sun tooth {tooth}"
        if len(teeth) > 1 and ident.carrier_symmetric:
            note += (
                f", indistinguishable from teeth {teeth} in the carrier IAS (identical planets "
                "meshing in phase)"
            )
        elif len(teeth) > 1:
            equivalents = [t for t in teeth if t != tooth]
            note += (
                f", told apart from teeth {equivalents} (where identical planets would see the "
                "same fault) by this carrier's small asymmetry (position or mesh phase errors, "
                "unequal pins): every tooth was scored"
            )
    others = [
        st
        for st in sel.starts
        if st["converged"] and st.get("tooth") is not None and st["tooth"] != sel.fault_tooth
    ]
    if others:
        nearest = min(others, key=lambda st: st["chi_square"])
        gap = nearest["chi_square"] - sel.chi_square
        note += (
            f"; the next-best tooth ({nearest['start']}) fits worse by chi-square {gap:.4g}"
            if gap >= 0
            else ""
        )
    return Estimate("fault_tooth", tooth, None, None, "tooth", True, note)


def _size_note(ident) -> str:
    mech = ident.mechanism
    if not mech.first_order:
        n = ident.symmetry.planets
        return (
            "modulation depth of the sun-planet stiffness (Eq. 14); the carrier IAS of "
            f"{n} identical, equally spaced planets sees it at second order (phase-independent) "
            f"and its phase at order {n}"
        )
    note = (
        "the sun's offset from its axis [um], a transmission error on every sun-planet line "
        "of action; the carrier IAS sees it at first order through the carrier's asymmetry"
    )
    if ident.carrier_symmetric:
        note += (
            " (this scenario's planets are identical and equally spaced: the offset cancels "
            "in the carrier torque to first order, so expect it not to be identifiable)"
        )
    return note


def _phase_absolute(ident) -> bool:
    """Whether the eccentricity's phase is told apart over the whole turn: the offset's
    signature on an asymmetric carrier comes from the asymmetry itself, which no turn of the
    sun maps onto itself."""
    return ident.mechanism.first_order and not ident.carrier_symmetric


def _upper_bound(ident, ecc, notes) -> float:
    """95 % upper bound on the size from the wider fit, else from the signatures."""
    mech = ident.mechanism
    upper = math.nan
    if ecc is not None and ecc.covariance is not None:
        i, j = (ecc.unknowns.index(n) for n in mech.unknowns)
        size, size_std, _, _ = depth_and_phase(
            *(ecc.values[n] for n in mech.unknowns), ecc.covariance[np.ix_([i, j], [i, j])]
        )
        # the depth's interval is a bound only where it is resolved (its signature vanishes
        # at zero depth); the offset's is linear, so its interval bounds it anywhere
        if math.isfinite(size_std) and (mech.first_order or size_std < size):
            upper = size + Z95 * size_std
    if math.isfinite(upper):
        return upper
    jacobian = notes.get("healthy_jacobian")
    if notes.get("depth_square_signature") is not None:
        upper = depth_detection_limit(notes["depth_square_signature"], jacobian)
    elif notes.get("offset_signatures") is not None:
        columns = np.asarray(notes["offset_signatures"]).T
        upper = max(linear_detection_limit(c, jacobian) for c in columns)
    if ecc is not None and math.isfinite(upper):
        upper = max(upper, mech.size_and_phase(ecc.values)[0])
    return upper


def _eccentricity(ident, verdict, fits, notes) -> tuple[Estimate, Estimate, float | None]:
    sel = fits[verdict]
    sym = ident.symmetry
    mech = ident.mechanism
    absolute = _phase_absolute(ident)
    period = 360.0 if absolute else sym.phase_period_deg
    if absolute:
        phase_note = (
            "the carrier's asymmetry (planet position or mesh phase errors, unequal pins) "
            "fixes the offset's phase: every phase is told apart"
        )
    elif sym.tooth_shift:
        phase_note = f"modulo {period:g} deg: {sym.note}"
    else:
        phase_note = "the carrier IAS tells every phase apart"
    if mech.unknowns[0] in sel.unknowns:
        i, j = (sel.unknowns.index(n) for n in mech.unknowns)
        cov = sel.covariance[np.ix_([i, j], [i, j])]
        size, size_std, phase, phase_std = depth_and_phase(
            *(sel.values[n] for n in mech.unknowns), cov
        )
        phase_deg = math.degrees(phase)
        if absolute:
            phase_c = phase_deg % 360.0
        else:
            tooth = sel.fault_tooth if sel.fault_tooth is not None else 0
            _, phase_c = canonical_fault_and_phase(
                tooth, phase_deg, sym, ident.model.params.gearset.sun_teeth
            )
        resolved = math.isfinite(size_std) and size > Z95 * size_std
        k = mech.report_scale
        size_e = Estimate(
            mech.estimate,
            k * size,
            k * size_std,
            interval(k * size, k * size_std, 0.0, k * mech.bound),
            mech.report_unit,
            math.isfinite(size_std),
            _size_note(ident),
        )
        std_deg = math.degrees(phase_std) if math.isfinite(phase_std) else math.inf
        note = phase_note
        if not resolved:
            note = (
                f"not identifiable: the {mech.noun} is consistent with zero, and a zero "
                "eccentricity has no phase; " + note
            )
        ci = (
            (phase_c - Z95 * std_deg, phase_c + Z95 * std_deg)
            if math.isfinite(std_deg)
            else (0.0, period)
        )
        phase_e = Estimate("eccentricity_phase_deg", phase_c, std_deg, ci, "deg", resolved, note)
        return size_e, phase_e, None if absolute else phase_deg
    wider = "eccentricity" if verdict == "healthy" else "both"
    upper = _upper_bound(ident, _fitted(fits, wider), notes)
    size_e = Estimate(
        mech.estimate,
        0.0,
        None,
        (0.0, mech.report_scale * min(upper, mech.bound)),
        mech.report_unit,
        True,
        f"no eccentricity in the selected {verdict!r} model; the upper end of the interval is "
        f"the 95 % bound from the {wider!r} fit, the selected model with an eccentricity added "
        + (
            "(its interval, or where the depth-squared signature would raise chi-square by "
            "3.84: the Jacobian of the carrier IAS with respect to (a, b) vanishes at zero "
            "depth)"
            if not mech.first_order
            else "(its interval, or where the offset's linear signature would raise chi-square "
            "by 3.84 in its weaker direction)"
        )
        + (
            "; this scenario's planets are identical and equally spaced, so the offset cancels "
            "in the carrier torque to first order: an offset up to the bound goes unseen here"
            if mech.first_order and ident.carrier_symmetric
            else ""
        ),
    )
    phase_e = Estimate(
        "eccentricity_phase_deg",
        None,
        None,
        None,
        "deg",
        False,
        "not identifiable: a zero eccentricity has no phase"
        + (f" (and a nonzero one only modulo {period:g} deg: {sym.note})" if period < 360 else ""),
    )
    return size_e, phase_e, None


def condition_estimates(ident, verdict: str, fits: dict, notes: dict) -> dict:
    """The estimates of the selected model: condition first, then the nuisance quantities."""
    size, phase, phase_deg = _eccentricity(ident, verdict, fits, notes)
    out = {
        "tooth_stiffness_loss": _loss(verdict, fits, notes),
        size.name: size,
        "eccentricity_phase_deg": phase,
        "fault_tooth": _tooth(ident, verdict, fits, phase_deg),
    }
    sel = fits[verdict]
    for name in sel.unknowns:
        if name not in NUISANCE_UNKNOWNS:
            continue
        value, std = sel.values[name], sel.std.get(name, math.inf)
        ok = math.isfinite(std)
        out[name] = Estimate(
            name,
            value,
            std,
            interval(value, std, *_reported_range(name)),
            UNITS[name],
            ok,
            "" if ok else "not identifiable from this recording (the Jacobian does not see it)",
        )
    return out
