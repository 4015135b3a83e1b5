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
often far worse: 937,437 against 32,143 on that planet record). On an asymmetric carrier the
fault's fit also chose its tooth among those the asymmetry barely parts (a ring tooth's class)
without the eccentricity, which can dominate the residual: the other teeth are placed and
tried beside the eccentricity the same way (a realistic ring record, tooth 79 beside a
21 um offset: the fault's fit took tooth 51 of its class, and the joint fit from it stayed
there at 3.35 times the noise).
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


def beside_starts(
    ladder, fault, ecc, placed: dict, representative: bool, alternatives=()
) -> list[Start]:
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
    alternatives : sequence of (int, dict)
        Other placements of the fault (its tooth, and the values that place it), tried
        beside the eccentricity with every branch: the teeth an asymmetric carrier tells
        apart from the fault fit's, which chose among them without the eccentricity.
    """
    mech = ladder.identifier.mechanism
    size, phase = mech.size_and_phase(ecc.values)
    size = min(max(size, mech.small), mech.largest)
    turns = branch_turns(ladder.identifier, representative)
    options = [(fault.fault_tooth, placed), *alternatives]
    costs = [
        (
            chi_square_at(ladder, dict(ecc.values, **where, **mech.values_of(size, phase + t))),
            k,
            b,
        )
        for k, (_, where) in enumerate(options)
        for b, t in enumerate(turns)
    ]
    best_cost, k, b = min(costs)
    tooth, where = options[k]
    turned = mech.values_of(size, phase + turns[b])
    said = f", the eccentricity turned {math.degrees(turns[b]):.0f} deg" if b else ""
    moved = f", tooth {tooth} placed" if k else ""
    from_ecc = Start(
        f"from the eccentricity fit{moved}{said}", tooth, dict(ecc.values, **where, **turned)
    )
    from_fault = Start(
        f"from the {fault.candidate}'s fit{said}",
        fault.fault_tooth,
        dict(fault.values, **turned),
    )
    if chi_square_at(ladder, from_fault.values) < best_cost:
        return [from_fault, from_ecc]
    return [from_ecc, from_fault]
