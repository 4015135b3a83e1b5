"""A recording against a baseline that told the planets' position errors only as a set.

A healthy gearbox's carrier IAS depends on the set of its planets' mesh phases, not on
which planet has which, where the planets are identical and mesh in phase (Table 1's 21 and
84 teeth on three planets): its baseline finds the errors up to their order
(:func:`.baseline_positions.position_branches`). What a later recording holds may tell them
apart: a sun tooth's fault meets the planets in their order, and the sun's offset reaches the
carrier through ``sum_i delta_i exp(j psi_i)``, which another order turns and scales. Measured
on the realistic gearbox P (benchmarks/baseline.py, 21 December 2026): with the errors of
planets 1 and 2 exchanged (the order the baseline started nearest) a 20 um offset read
``inconclusive`` at 1.79 times the noise, while a fault and a healthy recording were right.

:func:`identify_over_labellings` therefore identifies a recording that the tuned scenario's
order leaves ``inconclusive`` again under each other order the baseline could not exclude,
and keeps the best that explains it; the result says which order it used, or that none did.
"""

from __future__ import annotations

import dataclasses
import logging
import math

from planetias.model.planet_positions import (
    is_position_error,
    position_planet,
    with_position_errors,
)

from .result import ConvergenceError

__all__ = ["check_branches", "identify_over_labellings"]

log = logging.getLogger(__name__)


def _errors_deg(errors) -> str:
    return "[" + ", ".join(f"{math.degrees(e):.4g}" for e in errors) + "]"


def check_branches(baseline, planets: int) -> None:
    """ValueError (the report named) unless every tuned position names a planet of the set
    and every position branch has one error a planet."""
    if baseline is None:
        return
    for name in baseline.names:
        if is_position_error(name):
            try:
                position_planet(name, planets)
            except ValueError as error:
                raise ValueError(f"{baseline.source}: {error}") from None
    for errors in baseline.position_branches:
        if len(errors) != planets:
            raise ValueError(
                f"{baseline.source}: a position branch of {len(errors)} planets for a set of "
                f"{planets}"
            )


def identify_over_labellings(identifier, data, result, progress=None):
    """``result`` (``identifier``'s of ``data``), or the identification under another order
    of the baseline's position errors where that one explains the recording and ``result``
    does not (module notes). The chosen result's notes say so under ``position_labels``."""
    baseline = identifier.baseline
    branches = () if baseline is None else baseline.position_branches
    if not branches or result.verdict != "inconclusive":
        return result
    params = identifier.model.params
    current = params.gearset.position_errors
    plain = dataclasses.replace(baseline, position_branches=())
    best, tried = None, []
    for errors in branches:
        names = {f"planet_{i}_position_error": e for i, e in enumerate(errors) if i > 0}
        moved = with_position_errors(params, names)
        log.info("identifying again with the planets' errors in another order: %s deg",
                 _errors_deg(errors))  # fmt: skip
        build = type(identifier)  # an Identifier: this module is imported by its own
        other = build(moved, identifier.simulation, identifier.ppr, identifier.settings, plain)
        try:
            found = other.identify(data, progress)
        except (ValueError, ConvergenceError) as error:  # that order's fits: said, not raised
            tried.append(f"{_errors_deg(errors)} deg: not identified ({error})")
            continue
        ratio = found.adequacy.residual_over_noise
        tried.append(f"{_errors_deg(errors)} deg: {found.verdict} ({ratio:.3g} x noise)")
        if found.verdict != "inconclusive" and (
            best is None or found.adequacy.chi_square < best.adequacy.chi_square
        ):
            best = found
            chosen = errors
    shown = _errors_deg(current)
    left = f"{result.adequacy.residual_over_noise:.3g}"
    if best is None:
        note = (
            f"the baseline told the planets' position errors only as a set; in its order "
            f"{shown} deg the recording is left at {left} times the noise, and in none of the "
            f"other orders it could not exclude is it explained: {'; '.join(tried)}"
        )
        return dataclasses.replace(result, notes={**result.notes, "position_labels": note})
    note = (
        f"the baseline told the planets' position errors only as a set: in the tuned "
        f"scenario's order {shown} deg the recording was left at {left} times the noise; "
        f"identified with them in the order {_errors_deg(chosen)} deg, which it tells apart "
        f"(tried: {'; '.join(tried)})"
    )
    seconds = result.seconds + best.seconds
    return dataclasses.replace(best, notes={**best.notes, "position_labels": note}, seconds=seconds)
