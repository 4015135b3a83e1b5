"""What a finished baseline fit reports: its values, the ones held, its recordings' fits."""

from __future__ import annotations

import math

import numpy as np

from planetias.model.planet_positions import is_position_error
from planetias.model.structure import structural_value

from .baseline_inputs import PARAMETER_CANDIDATES
from .baseline_positions import position_branches, position_scale
from .baseline_result import BaselineResult, RecordFit, TunedValue, UntoldValue

__all__ = ["baseline_result"]


def baseline_result(
    fitter, fitted, outcome, records, verdict, iterations, seconds
) -> BaselineResult:
    """The :class:`.baseline_result.BaselineResult` of a finished fit: the fitted values with
    their standard deviations (widened by the fit's own residual where it exceeds the noise),
    the values held and why, how the model meets each recording."""
    theta = outcome.theta
    values = fitter._unpack(fitted, theta, records)
    n_data = fitter.lines * len(records)
    residuals = outcome.residuals[:n_data]
    dof = max(
        n_data - (theta.size - len(fitted)) - sum(verdict["classes"][n] == "tuned" for n in fitted),
        1,
    )
    chi2 = float(residuals @ residuals)
    birge = math.sqrt(max(1.0, chi2 / dof))  # an inadequate fit widens every interval
    names = list(fitted)
    std = np.array([verdict["std"][n] for n in names]) * birge
    scale = position_scale(fitter.settings.prior_std)
    branches = position_branches(fitter, fitted, theta, records, chi2)
    tuned_values = []
    for i, name in enumerate(names):
        estimate = values[name]
        additive = is_position_error(name)
        spread = 1.96 * std[i]
        interval = (estimate * math.exp(-spread), estimate * math.exp(spread))
        if additive:  # its standard deviation in radians (:mod:`.baseline_positions`)
            std[i] *= scale
            interval = (estimate - 1.96 * std[i], estimate + 1.96 * std[i])
        tuned_values.append(
            TunedValue(
                name=name,
                unit=_unit(name),
                scenario=fitter.scenario_value(name),
                estimate=estimate,
                relative_std=float(std[i]),
                interval95=interval,
                additive=additive,
                # fitted because an earlier fit informed it: reported with its reason
                kind="tuned"
                if verdict["classes"][name] == "tuned" and not (additive and branches)
                else "combined",
                note=_branch_note(branches)
                if additive and branches
                else verdict["reasons"].get(name, ""),
            )
        )
    untold = [
        UntoldValue(
            name,
            _unit(name),
            fitter.scenario_value(name),
            verdict["reasons"][name],
            verdict["std"][name] * (scale if is_position_error(name) else 1.0),
        )
        for name in fitter.candidates
        if name not in fitted
    ]
    untold += [
        UntoldValue(name, _unit(name), _safe_value(fitter, name), reason, math.inf)
        for name, reason in fitter.absent.items()
    ]
    fits = []
    lines = fitter.lines
    for r, record in enumerate(records):
        part = residuals[r * lines : (r + 1) * lines]
        fits.append(
            RecordFit(
                source=record.source,
                load_torque=record.load,
                input_speed=float(record.speed),
                encoder_offset=float(record.offset),
                noise_rms=float(record.noise),
                residual_over_noise=float(math.sqrt(float(part @ part) / part.size)),
            )
        )
    correlation = np.eye(len(names))
    if names:  # the classification's posterior, every candidate free
        index = {n: i for i, n in enumerate(verdict["std"])}
        full = verdict["correlation"]
        pick = [index[n] for n in names]
        correlation = full[np.ix_(pick, pick)]
    return BaselineResult(
        tuned=tuple(tuned_values),
        untold=tuple(untold),
        correlation=correlation,
        records=tuple(fits),
        information=verdict["information"],
        chi_square=chi2,
        degrees_of_freedom=dof,
        converged=outcome.converged,
        message=outcome.message,
        iterations=iterations,
        seconds=seconds,
        parameters=fitter.parameters_at(values),
        floor=fitter.floor,
        prior_std=fitter.settings.prior_std,
        position_branches=tuple(branches),
    )


def _branch_note(branches) -> str:
    best = branches[0]
    shown = ", ".join(f"{e:.4g}" for e in best["errors_deg"])
    return (
        "told only as a set, not which planet has which: the same errors given to the planets "
        f"in another order, [{shown}] deg, fit within {best['delta_chi_square']:+.3g} of "
        f"chi-square ({len(branches)} such order(s) in all); a tooth fault or the sun's "
        "offset tells them apart, a healthy recording does not"
    )


def _unit(name: str) -> str:
    if is_position_error(name):
        return "rad"
    return "-" if name in PARAMETER_CANDIDATES else structural_value(name).unit


def _safe_value(baseline, name: str) -> float:
    try:
        return baseline.scenario_value(name)
    except ValueError:
        return math.nan
