"""Model selection between healthy, localized fault, eccentricity and both.

Each candidate is fitted to the same record. The residuals are in units of their own standard
deviation, known before any fit: the noise measured from the period scatter and the
prediction's numerical floor (:class:`~.fit.PeriodicResiduals`). The log-likelihood
is then ``-chi2/2`` up to a constant common to every candidate (``chi2`` the candidate's sum
of squared scaled residuals), and

* ``AIC = 2 k + chi2`` (Akaike),
* ``BIC = k ln n + chi2`` (Schwarz),

with ``k`` the candidate's estimated quantities (the discrete fault tooth counts as one) and
``n`` the record's IAS samples. (The form with the variance estimated from each candidate's
own rss, ``n ln(rss/n)``, agrees with it to first order on a noisy record; on a noise-free
one the rss is the integrator's error, and a candidate that lowered it by one per cent
gained n/100 = 250 against a penalty of 10 per unknown.)

The verdict is the candidate with the least BIC by default: with n = 25 000 samples AIC's
penalty of 2 per unknown admits a spurious eccentricity (two unknowns, chi-square with two
degrees of freedom above 4) in 13.5 % of healthy records, BIC's ``ln n = 10`` in 5e-5 of
them. The evidence for each candidate is its weight
``exp(-delta/2) / sum`` and, against the selected one, Kass and Raftery's (1995) words for
``delta BIC``: 0-2 "not worth more than a bare mention", 2-6 "positive", 6-10 "strong",
above 10 "very strong".

Candidates that did not converge are listed with ``converged = False`` and take no part;
whether a verdict then stands is :meth:`.identify.Identifier._conclude`'s decision.
"""

from __future__ import annotations

import math

from .result import Evidence

__all__ = ["CRITERIA", "bic_strength", "compare"]

CRITERIA = ("bic", "aic")


def bic_strength(delta: float) -> str:
    """Kass and Raftery's words for a BIC difference against the best model."""
    if delta <= 0:
        return "selected"
    if delta < 2:
        return "not worth more than a bare mention"
    if delta < 6:
        return "positive evidence against"
    if delta < 10:
        return "strong evidence against"
    return "very strong evidence against"


def compare(fits: dict, criterion: str = "bic") -> tuple[str, tuple[Evidence, ...]]:
    """Information criteria of the fitted candidates and the selected one.

    Parameters
    ----------
    fits : dict of str -> CandidateFit
        The candidates' fits.
    criterion : {'bic', 'aic'}

    Returns
    -------
    verdict : str
        The candidate with the least criterion among the converged ones.
    evidence : tuple of Evidence
        One per candidate, in the order of ``fits``.

    Raises
    ------
    ValueError
        Unknown criterion, or no converged candidate.
    """
    if criterion not in CRITERIA:
        raise ValueError(f"{criterion=} is not one of {CRITERIA}")
    rows = []
    for name, fit in fits.items():
        n = fit.n_samples
        k = len(fit.unknowns) + (1 if fit.fault_tooth is not None else 0)
        log_l = -0.5 * fit.chi_square
        rows.append((name, fit, k, log_l, 2 * k - 2 * log_l, k * math.log(n) - 2 * log_l))
    converged = [row for row in rows if row[1].converged]
    if not converged:
        raise ValueError("no candidate model converged: nothing to select")
    best_aic = min(row[4] for row in converged)
    best_bic = min(row[5] for row in converged)
    w_aic = {row[0]: math.exp(-0.5 * (row[4] - best_aic)) for row in converged}
    w_bic = {row[0]: math.exp(-0.5 * (row[5] - best_bic)) for row in converged}
    sum_aic, sum_bic = sum(w_aic.values()), sum(w_bic.values())
    key = 5 if criterion == "bic" else 4
    verdict = min(converged, key=lambda row: row[key])[0]
    evidence = []
    for name, fit, k, log_l, aic, bic in rows:
        ok = fit.converged
        evidence.append(
            Evidence(
                candidate=name,
                n_unknowns=k,
                converged=ok,
                rss=fit.rss,
                log_likelihood=log_l,
                aic=aic,
                bic=bic,
                delta_aic=aic - best_aic,
                delta_bic=bic - best_bic,
                akaike_weight=w_aic[name] / sum_aic if ok else 0.0,
                bic_weight=w_bic[name] / sum_bic if ok else 0.0,
                strength=bic_strength(bic - best_bic) if ok else "did not converge",
            )
        )
    return verdict, tuple(evidence)
