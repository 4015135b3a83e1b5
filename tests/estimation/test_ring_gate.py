"""When the ring's candidates are fitted: :func:`.ring_candidates.cannot_win` on stand-in fits.

Tiers (DESIGN.md section 8): invariants. Each ring candidate's criterion is estimated from its
own base (the ring fault from the healthy fit, the ring fault beside the eccentricity from the
eccentricity fit) less the best ring tooth's linearised gain there, with two unknowns more,
and the ring is skipped only when neither estimate beats the best sun candidate. The criteria
are written out by hand here (BIC: chi-square plus ``k ln n``).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

from planetias.estimation.ring_candidates import cannot_win

N = 10_000
LN = math.log(N)


def fit(chi_square, unknowns, tooth=None, converged=True):
    return SimpleNamespace(
        chi_square=chi_square,
        unknowns=tuple(f"u{i}" for i in range(unknowns)),
        fault_tooth=tooth,
        n_samples=N,
        converged=converged,
    )


def sun_fits(eccentricity_converged=True):
    """An eccentricity recording: the eccentricity fit (7 unknowns) 1000 below the healthy
    fit (5 unknowns), the fault fit (6 unknowns and a tooth) no better than the healthy one."""
    return {
        "healthy": fit(10_000.0, 5),
        "localized fault": fit(9_995.0, 6, tooth=0),
        "eccentricity": fit(9_000.0, 7, converged=eccentricity_converged),
    }


def test_each_ring_candidate_is_judged_from_its_own_base():
    fits = sun_fits()
    best = 9_000.0 + 7 * LN
    # beside the eccentricity: 9000 + 9 ln n - gain against 9000 + 7 ln n, so a gain above
    # 2 ln n (18.4) could win and one below it cannot
    assert 9_000.0 + 9 * LN - 25.0 < best
    assert not cannot_win(fits, {"healthy": 25.0, "eccentricity": 25.0}, "bic")
    assert cannot_win(fits, {"healthy": 25.0, "eccentricity": 10.0}, "bic")
    # the healthy fit's gain alone (the ring fault by itself): 10000 + 7 ln n - gain
    assert cannot_win(fits, {"healthy": 25.0}, "bic")
    assert not cannot_win(fits, {"healthy": 1_100.0}, "bic")
    # a large gain beside the healthy fit wins whatever the eccentricity's says
    assert not cannot_win(fits, {"healthy": 1_100.0, "eccentricity": 0.0}, "bic")


def test_an_unconverged_base_is_no_base_and_aic_counts_two_per_unknown():
    fits = sun_fits(eccentricity_converged=False)
    # the eccentricity fit cannot carry a ring candidate, and the best sun candidate is
    # then the healthy fit (10000 + 5 ln n; the fault fit's 9995 + 7 ln n is above it)
    assert cannot_win(fits, {"healthy": 5.0, "eccentricity": 1e9}, "bic")
    assert not cannot_win(fits, {"healthy": 30.0, "eccentricity": 0.0}, "bic")
    assert not cannot_win(fits, {"eccentricity": 1e9}, "bic")  # no base: nothing excluded
    # AIC: 9000 + 2*9 - gain against 9000 + 2*7
    assert not cannot_win(sun_fits(), {"eccentricity": 4.5}, "aic")
    assert cannot_win(sun_fits(), {"eccentricity": 3.5}, "aic")
