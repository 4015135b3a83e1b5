"""The starts of a ring's or a planet's fault beside the eccentricity, on the right branch.

The fault's and the eccentricity's own fits give the joint fit two starts: the fault's fit
with the eccentricity added, and the eccentricity's fit with the fault placed. The sun's fit
places the eccentricity's phase only modulo its period (120 deg on three identical, equally
spaced planets), and where the carrier cannot tell which planet is faulty, or which of a ring
tooth's class, the fault is fitted on a representative (planet 0; a ring tooth below
``Z_r / N``): relabelling the planets turns the eccentricity by ``360/N`` deg, so beside the
representative one branch of the phase is right and the others are not. A fit started on a
wrong branch crawls to the right one along a curved valley, the phase turning a few degrees
an iteration (measured on the planet test's seed-13 record, tests/estimation/
test_ring_candidates.py: 21 iterations, 72.5 s, from chi-square 951,900; from the right
branch 5 iterations; the ring test's seed-11 record: 20 iterations, from the right branch 8).

:func:`beside_starts` tries each branch at the eccentricity fit's start (one prediction
each), turns both starts to the best, and puts the one with the lower chi-square first (the
fault's fit has absorbed part of the eccentricity into its nuisance values, and its start is
often far worse: 937,437 against 32,143 on that planet record).
"""

from __future__ import annotations

import math

import numpy as np

from .candidates import Start

__all__ = ["beside_starts", "branch_turns", "chi_square_at"]


def chi_square_at(ladder, values: dict) -> float:
    """The chi-square of ``ladder``'s prediction at ``values`` (inf where it has no
    meaning) [-]."""
    res = ladder.residuals((), values)
    r = res.residuals(res.problem.theta_of(values))
    return float(r @ r) if np.all(np.isfinite(r)) else math.inf


def branch_turns(identifier, representative: bool) -> list[float]:
    """The turns of the eccentricity's phase [rad] a start must try: multiples of the phase
    period, or of ``360/N`` deg where the fault is fitted on a ``representative`` of the
    planets' symmetry."""
    period = 360.0 / identifier.symmetry.planets if representative else identifier.phase_period_deg
    count = max(1, round(360.0 / period))
    return [2.0 * math.pi * k / count for k in range(count)]


def beside_starts(ladder, fault, ecc, placed: dict, representative: bool) -> list[Start]:
    """The joint fit's two starts, turned to the best branch, the better first.

    Parameters
    ----------
    ladder : Ladder
        The gear's ladder (its prediction, average and noise).
    fault, ecc : CandidateFit
        The fault's and the eccentricity's fits over the ladder's period.
    placed : dict
        The fault's values placed beside the eccentricity's fit (its tooth, loss, planet).
    representative : bool
        Whether the fault is fitted on a representative of the planets' symmetry.
    """
    mech = ladder.identifier.mechanism
    size, phase = mech.size_and_phase(ecc.values)
    size = min(max(size, mech.small), mech.largest)
    beside = dict(ecc.values, **placed)
    turns = branch_turns(ladder.identifier, representative)
    costs = [chi_square_at(ladder, dict(beside, **mech.values_of(size, phase + t))) for t in turns]
    best = int(np.argmin(costs))
    turned = mech.values_of(size, phase + turns[best])
    said = f", the eccentricity turned {math.degrees(turns[best]):.0f} deg" if best else ""
    tooth = fault.fault_tooth
    from_ecc = Start(f"from the eccentricity fit{said}", tooth, dict(beside, **turned))
    from_fault = Start(
        f"from the {fault.candidate}'s fit{said}", tooth, dict(fault.values, **turned)
    )
    if chi_square_at(ladder, from_fault.values) < costs[best]:
        return [from_fault, from_ecc]
    return [from_ecc, from_fault]
