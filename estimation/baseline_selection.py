"""What healthy recordings tell about each structural value, with every other one free.

A baseline's unknowns are the logarithms ``u_j`` of each candidate's ratio to the
scenario's value, with a prior: the scenario's value known to a factor ``exp(prior_std)``
(one standard deviation). The information the recordings add is the weighted Jacobian's,
the operating points (speed, encoder alignment) projected out; the posterior covariance is
``(F + I / prior_std^2)^-1``. Each candidate is then:

* **tuned**: its posterior standard deviation, every other candidate free, is at most
  ``identified_std``: the recordings tell it whatever the others are;
* **combined**: the recordings inform it (its posterior standard deviation is below
  :data:`HOLD_FRACTION` of the prior's) but only together with others (the partner with
  which it is most correlated is named): it is fitted, and moves along that combination as
  little as the prior lets it;
* **held**: the recordings add nothing worth fitting; it stays at the scenario's value.

A value is never reported tuned because another was held fixed: exchangeable values (a
planet pin and the carrier shaft, both in series with the meshes) are each uncertain,
however well their combination is told.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["HOLD_FRACTION", "PRIOR_STD", "classify"]

PRIOR_STD = math.log(2.0)
"""The scenario's value known to a factor of two, one standard deviation [-] (of the
logarithm): nobody knows a real gearbox's damping to 25 % or its pins to 30 %."""

HOLD_FRACTION = 0.9
"""A candidate whose posterior standard deviation stays above this fraction of the prior's
is held at the scenario's value (the recordings add less than a quarter of the prior's
information) [-]."""


def classify(
    jacobian, names, shared: int, prior_std: float, identified_std: float, shown=None
) -> dict:
    """Tuned, combined and held candidates from a weighted Jacobian.

    Parameters
    ----------
    jacobian : ndarray (m, shared + k)
        Weighted residuals' derivative, the first ``shared`` columns per unit of each
        candidate's log-ratio, the others the operating points'.
    names : sequence of str
        The first ``shared`` columns' candidates.
    prior_std, identified_std : float
        [-], of the log-ratios (or of the coordinates scaled like them,
        :mod:`.baseline_positions`).
    shown : dict of str -> callable, optional
        ``shown[name](std) -> str``: how a candidate's coordinate standard deviation reads in
        the reasons (default: as a relative one, in per cent).

    Returns
    -------
    dict
        ``classes`` (name -> 'tuned', 'combined' or 'held'), ``std`` (name -> posterior
        standard deviation, all free), ``correlation`` (their posterior correlation, in
        ``names``' order), ``partner`` (name -> (name, correlation) of its most
        correlated candidate), ``reasons`` (name -> sentence, for the combined and held) and
        ``information`` (``rank``, ``candidates``, ``condition``, ``singular_values`` of the
        information matrix without the prior).
    """
    jac = np.asarray(jacobian, dtype=float)
    names = tuple(names)
    columns = jac[:, :shared]
    nuisance = jac[:, shared:]
    if nuisance.shape[1]:
        q, _ = np.linalg.qr(nuisance)
        columns = columns - q @ (q.T @ columns)
    information = columns.T @ columns
    singular = np.linalg.svd(columns, compute_uv=False) if shared else np.array([])
    tolerance = singular.max() * 1e-10 if singular.size else 0.0
    rank = int(np.sum(singular > tolerance))
    condition = math.inf
    if singular.size and singular.min() > 0:
        condition = float((singular.max() / singular.min()) ** 2)
    posterior = None
    if shared:  # symmetric to rounding: the information matrix's condition reaches 1e34
        posterior = np.linalg.inv(information + np.eye(shared) / prior_std**2)
        posterior = 0.5 * (posterior + posterior.T)
    std = np.sqrt(np.diag(posterior)) if shared else np.array([])
    corr = posterior / np.outer(std, std) if shared else None
    classes, reasons, partner = {}, {}, {}
    shown = dict(shown or {})
    for j, name in enumerate(names):
        say = shown.get(name, _percent)
        if shared > 1:
            others = np.abs(corr[j]).copy()
            others[j] = -1.0
            k = int(np.argmax(others))
            partner[name] = (names[k], float(corr[j, k]))
        alone = math.inf
        if information[j, j] > 0:
            alone = 1.0 / math.sqrt(information[j, j])
        if std[j] <= identified_std:
            classes[name] = "tuned"
        elif std[j] < HOLD_FRACTION * prior_std:
            classes[name] = "combined"
            other, r = partner.get(name, ("", 0.0))
            reasons[name] = (
                f"told only in combination (most with {other}, correlation {r:+.3f}): "
                f"{say(std[j])} with every other value free, {say(alone)} were "
                f"the others known (needs {say(identified_std)}); fitted along the "
                "combination, as little as the prior allows"
            )
        else:
            classes[name] = "held"
            reasons[name] = (
                f"the recordings add almost nothing: {say(std[j])} against the prior's "
                f"{say(prior_std)} ({say(alone)} were the others known); held at "
                "the scenario's value"
            )
    return {
        "classes": classes,
        "std": {n: float(s) for n, s in zip(names, std, strict=True)},
        "correlation": corr if shared else np.zeros((0, 0)),
        "partner": partner,
        "reasons": reasons,
        "information": {
            "rank": rank,
            "candidates": shared,
            "condition": condition,
            "singular_values": [float(s) for s in singular],
        },
    }


def _percent(relative: float) -> str:
    if not math.isfinite(relative):
        return "nothing"
    return f"+-{100.0 * relative:.3g} %"
