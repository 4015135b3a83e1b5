"""Identification against a tuned scenario: the baseline's uncertainty, and what would explain
a residual the candidates leave.

* :class:`TunedUncertainty`: the tuned values' covariance from a baseline's report;
* :func:`fold_tuned`: a candidate fit's covariance with the tuned values' uncertainty folded
  in. The tuned values are held at their estimates in the fit, and an error ``du`` in them
  moves the fitted unknowns by ``A du`` with ``A = (J^T J)^-1 J^T J_u`` (``J`` the fit's
  weighted Jacobian, ``J_u`` the tuned values'), so the covariance gains ``A S A^T`` (``S``
  the baseline's). It goes into the intervals; the adequacy test is the recording's own
  residual against its noise, unchanged.
* :func:`explaining_values`: for a fit that does not explain its recording, which structural
  value (tuned or not) would, freed, lower the chi-square most: a score test, each value's
  derivative projected on what the fit's own unknowns cannot do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetias.model.dynamics import PARAMETER_INDEX, PARAMETER_NAMES
from planetias.model.planet_positions import (
    is_position_error,
    position_direction,
    position_error_names,
)
from planetias.model.structure import STRUCTURAL_VALUES, structural_value, structure_derivative

from .prediction import model_direction

__all__ = ["TunedUncertainty", "change_text", "explaining_values", "fold_tuned"]

_PARAMETERS = ("mesh_damping_ratio", "mesh_stiffness_factor")


@dataclass(frozen=True)
class TunedUncertainty:
    """The tuned values of a baseline with the covariance of their log-ratios.

    Attributes
    ----------
    names : tuple of str
    covariance : ndarray (k, k)
        Of ``log(value / estimate)`` [-]; a planet's position error's entries of the error
        itself [rad] (:mod:`.baseline_positions`).
    source : str
        The report it came from.
    recordings : tuple of str
        The recordings the baseline was tuned from.
    position_branches : tuple of tuple of float
        Every planet's position error [rad] in each other order the baseline's recordings
        fit as well as the tuned one (:func:`.baseline_positions.position_branches`): a
        recording it leaves unexplained is identified again in them
        (:mod:`.position_labels`).
    """

    names: tuple
    covariance: np.ndarray
    source: str = ""
    recordings: tuple = ()
    position_branches: tuple = ()

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        for name in names:
            if name not in _PARAMETERS and not is_position_error(name):
                structural_value(name)  # ValueError listing the names
        cov = np.asarray(self.covariance, dtype=float)
        if cov.shape != (len(names), len(names)):
            raise ValueError(
                f"{self.source}: covariance of shape {cov.shape} for {len(names)} tuned values"
            )
        if not (np.all(np.isfinite(cov)) and np.allclose(cov, cov.T, rtol=1e-6, atol=1e-12)):
            raise ValueError(f"{self.source}: the covariance must be finite and symmetric")
        if names and np.linalg.eigvalsh(0.5 * (cov + cov.T)).min() < -1e-9 * max(
            1.0, float(np.abs(cov).max())
        ):
            raise ValueError(f"{self.source}: the covariance is not positive semi-definite")
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "covariance", cov)
        object.__setattr__(self, "recordings", tuple(str(r) for r in self.recordings))
        branches = tuple(tuple(float(e) for e in b) for b in self.position_branches)
        for branch in branches:
            if not all(math.isfinite(e) and abs(e) < 0.5 for e in branch):
                raise ValueError(
                    f"{self.source}: position branch {list(branch)!r} rad must be finite and "
                    "below 0.5"
                )
        object.__setattr__(self, "position_branches", branches)

    def as_dict(self) -> dict:
        """Plain JSON data: where it came from and what it tuned."""
        std = np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))
        return {
            "report": self.source,
            "recordings": list(self.recordings),
            "tuned": {n: float(s) for n, s in zip(self.names, std, strict=True)},
            "uncertainty": "folded into the intervals (the adequacy test is the recording's "
            "own residual against its noise)",
        }


def _log_directions(identifier, p, names, prediction) -> list:
    """The model's directions per unit of each value's log-ratio (a position error's: per
    radian), at ``p``."""
    model = identifier.model
    form = prediction.form
    params = model.params
    out = []
    for name in names:
        if name in _PARAMETERS:
            out.append((name, float(p[PARAMETER_INDEX[name]])))
        elif is_position_error(name):
            out.append((position_direction(form, p, name, params), 1.0))
        else:
            value = structural_value(name).get(params)
            ds = structure_derivative(model, params, name) * value
            out.append((form.structure_direction(name, p, ds), 1.0))
    return out


def _weighted_jacobians(identifier, fit, average, noise, floor, names, prediction=None):
    """The fit's weighted Jacobian in its physical unknowns and that of ``names``' log-ratios
    (``prediction``: the fit's, default the identifier's over the sun's period)."""
    prediction = identifier.prediction if prediction is None else prediction
    p = np.array([fit.values[n] for n in PARAMETER_NAMES])
    offset = float(fit.values.get("encoder_offset", 0.0))
    weights = average.weights(noise, floor)
    own = [u for u in fit.unknowns if u != "ias_offset"]
    extra = _log_directions(identifier, p, names, prediction)
    directions = [model_direction(u) for u in own] + [d for d, _ in extra]
    _, d = prediction.jacobian(p, offset, directions)
    fit_columns = np.zeros((average.lines, len(fit.unknowns)))
    for i, u in enumerate(own):
        fit_columns[:, fit.unknowns.index(u)] = d[:, i]
    if "ias_offset" in fit.unknowns:
        fit_columns[:, fit.unknowns.index("ias_offset")] = 1.0
    tuned_columns = d[:, len(own) :] * np.array([s for _, s in extra])[None, :]
    return weights[:, None] * fit_columns, weights[:, None] * tuned_columns, weights, p, offset


def fold_tuned(identifier, fit, tuned: TunedUncertainty, average, noise, floor, prediction=None):
    """``fit`` with the tuned values' uncertainty in its covariance (see the module notes);
    unchanged when it did not converge or fits every tuned value itself. ``prediction`` is
    the fit's (default the identifier's, over the sun's period; a ring's or a planet's fit
    over its own period passes its ladder's, with that ladder's ``average``)."""
    import dataclasses

    from .uncertainty import correlation

    if not fit.converged or fit.covariance is None or not tuned.names:
        return fit
    keep = [i for i, n in enumerate(tuned.names) if n not in fit.unknowns]
    if not keep:
        return fit
    names = [tuned.names[i] for i in keep]
    sigma = tuned.covariance[np.ix_(keep, keep)]
    j_fit, j_tuned, *_ = _weighted_jacobians(
        identifier, fit, average, noise, floor, names, prediction
    )
    gain = np.linalg.pinv(j_fit.T @ j_fit) @ (j_fit.T @ j_tuned)
    cov = np.asarray(fit.covariance) + gain @ sigma @ gain.T
    finite = np.isfinite(np.diag(np.asarray(fit.covariance)))
    std = {
        u: (float(math.sqrt(cov[i, i])) if finite[i] else math.inf)
        for i, u in enumerate(fit.unknowns)
    }
    return dataclasses.replace(fit, covariance=cov, std=std, correlation=correlation(cov))


def explaining_values(identifier, fit, average, noise, floor, limit: int = 3) -> list[dict]:
    """The structural values that would, freed, lower ``fit``'s chi-square most.

    Each candidate's weighted derivative (per unit of its log-ratio; a planet's position
    error's per radian) is projected on what the fit's own unknowns cannot do; freeing it
    alone would lower the chi-square by ``(g.r)^2 / (g.g)`` to first order. Returns up to
    ``limit`` entries (``name``, ``chi_square_gain``, and the change that gives it:
    ``log_change`` [-] of a scaled value, ``change_rad`` of a position error, the other
    None), largest gain first.
    """
    model = identifier.model
    names = [
        n
        for n in (*_PARAMETERS, *(v.name for v in STRUCTURAL_VALUES))
        if n not in fit.unknowns and _tunable(model, n)
    ]
    names += list(position_error_names(model.params.gearset.planets))
    if not names:
        return []
    j_fit, j_tuned, weights, p, offset = _weighted_jacobians(
        identifier, fit, average, noise, floor, names
    )
    predicted = identifier.prediction.ias(p, offset) + float(fit.values.get("ias_offset", 0.0))
    r = weights * (predicted - average.mean)
    q, _ = np.linalg.qr(j_fit)
    g = j_tuned - q @ (q.T @ j_tuned)
    rows = []
    for k, name in enumerate(names):
        norm = float(g[:, k] @ g[:, k])
        if norm <= 0:
            continue
        score = float(g[:, k] @ r)
        additive = is_position_error(name)
        rows.append(
            {
                "name": name,
                "chi_square_gain": score**2 / norm,
                "log_change": None if additive else -score / norm,
                "change_rad": -score / norm if additive else None,
            }
        )
    rows.sort(key=lambda row: -row["chi_square_gain"])
    return rows[:limit]


def _tunable(model, name: str) -> bool:
    if name in _PARAMETERS:
        return float(model.nominal_parameters[PARAMETER_INDEX[name]]) > 0
    value = structural_value(name).get(model.params)
    if not (math.isfinite(value) and value > 0):
        return False
    return bool(np.any(structure_derivative(model, model.params, name)))


def change_text(row: dict) -> str:
    """An explaining value's change (:func:`explaining_values`) as a reader takes it: per
    cent of a scaled value, degrees of a planet's position."""
    if row.get("change_rad") is not None:
        return f"{math.degrees(row['change_rad']):+.3g} deg"
    return f"{100 * math.expm1(row['log_change']):+.3g} %"
