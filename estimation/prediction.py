"""The model's carrier IAS over one excitation period, by phase, with its exact Jacobian.

Every excitation of the set repeats over the excitation period P (a quarter carrier turn,
625 encoder lines, for the paper's set), so a stationary record's IAS by phase (the intervals
ending at lines ``j (mod L)``) is compared with the model's periodic orbit over one period.
The orbit is the fixed point of the period map of the fixed-step collocation
(:class:`planetias.model.collocation.LineCollocation`): one linear solve, no shooting; its
derivative with respect to every parameter is the same solve with another source, and the
encoder's observation (:mod:`.observation`) is differentiated by the chain rule. The
prediction is therefore a smooth, deterministic function of the parameters.

The resolution (steps per line) is chosen once per gear set by :func:`choose_substeps`, the
coarsest whose IAS changes by less than :data:`RESOLUTION_TOLERANCE` of the mean speed when
refined.
"""

from __future__ import annotations

import math

import numpy as np

from planetias.model.affine_form import ANGLE, AffineForm
from planetias.model.collocation import LineCollocation

from .observation import EncoderObservation

__all__ = [
    "RESOLUTION_TOLERANCE",
    "PeriodicPrediction",
    "choose_substeps",
    "lines_per_period",
    "model_direction",
]

RESOLUTION_TOLERANCE = 5e-9
"""Largest rms change of the predicted IAS on refining the grid, relative to the mean speed:
5e-9 of 19 rad/s is 1e-7 rad/s for the paper's set, below the 5e-7 rad/s to which a
CVODES simulation at rtol 1e-8 reproduces it [-]."""

_SUBSTEPS = (1, 2, 3, 4, 6, 8, 12, 16)


def lines_per_period(model, ppr: int) -> int:
    """Encoder lines in one excitation period; ValueError when not a whole number."""
    g = model.params.gearset
    lines = ppr * g.sun_teeth / g.ring_teeth
    if abs(lines - round(lines)) > 1e-9:
        raise ValueError(
            f"one excitation period holds {lines:.6g} encoder lines (PPR {ppr} x Zs "
            f"{g.sun_teeth} / Zr {g.ring_teeth}), not a whole number: the periodic mode needs "
            "whole lines; use mode='multiple_shooting'"
        )
    return round(lines)


def model_direction(name: str):
    """The model's direction of an unknown: ``encoder_offset`` moves the grid (the angle)."""
    return ANGLE if name == "encoder_offset" else name


def meaningful(solution) -> bool:
    """Whether a periodic solution means anything: finite, stable, and every mesh stiffness
    positive at its nodes (Eq. 14's depth below 1)."""
    stiff = solution.maps.excitations.k
    return bool(np.all(np.isfinite(solution.states)) and solution.stable and stiff.min() > 0)


def by_phase(values: np.ndarray) -> np.ndarray:
    """Intervals ending at lines 1..L reordered by phase ``line mod L`` (axis 0)."""
    return np.concatenate([values[-1:], values[:-1]])


class PeriodicPrediction:
    """The model's carrier IAS by phase on its periodic orbit.

    Parameters
    ----------
    model : PlanetaryModel
    ppr : int
        Encoder lines per revolution [-].
    substeps : int, optional
        Collocation steps per line (default: :func:`choose_substeps` at the model's
        nominal parameters).
    form : AffineForm, optional
        The model's affine form, shared with other predictions of the same model.
    lines : int, optional
        Encoder lines of the period (default :func:`lines_per_period`, the sun's; a ring
        fault's is a carrier turn, :func:`~planetias.model.fault_timing.excitation_lines`).
    """

    def __init__(
        self, model, ppr: int, substeps: int | None = None, form=None, lines: int | None = None
    ):
        self.model = model
        self.ppr = int(ppr)
        self.lines = lines_per_period(model, self.ppr) if lines is None else int(lines)
        form = AffineForm(model) if form is None else form
        if substeps is None:
            substeps, self.resolution_error = choose_substeps(model, self.ppr, form)
        else:
            self.resolution_error = math.nan
        self.collocation = LineCollocation(model, self.ppr, self.lines, substeps, form=form)
        self.observation = EncoderObservation(model, self.ppr, self.collocation.form)
        self.evaluations = 0
        self._cache: tuple | None = None

    @property
    def substeps(self) -> int:
        """Collocation steps per encoder line."""
        return self.collocation.substeps

    @property
    def form(self):
        """The model's affine form (its structure directions are this prediction's)."""
        return self.collocation.form

    def solve(self, p: np.ndarray, encoder_offset: float):
        """The periodic solution at ``p`` with the encoder at ``encoder_offset`` [rad]."""
        p = np.asarray(p, dtype=float)
        key = (p.tobytes(), float(encoder_offset))
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        self.evaluations += 1
        offset = self.observation.grid_offset(encoder_offset)
        solution = self.collocation.periodic(p, offset)
        self._cache = (key, solution)
        return solution

    def angles(self, encoder_offset: float) -> np.ndarray:
        """Grid angles of the period's L + 1 lines [rad]."""
        return self.collocation.line_grid(self.observation.grid_offset(encoder_offset))

    def ias(self, p: np.ndarray, encoder_offset: float = 0.0) -> np.ndarray:
        """Predicted IAS by phase (L,) [rad/s]; NaN where the model has no meaning: a mesh
        stiffness that is not positive somewhere (Eq. 14's depth at 1 or more), or no stable
        periodic orbit."""
        solution = self.solve(p, encoder_offset)
        if not meaningful(solution):
            return np.full(self.lines, np.nan)
        ias = self.observation.ias(solution.states, p, self.angles(encoder_offset))
        return by_phase(ias)

    def jacobian(self, p: np.ndarray, encoder_offset: float, directions) -> tuple:
        """``(ias, d ias / d direction)`` by phase: (L,), (L, D).

        ``directions`` are unknowns' names (model parameters and ``encoder_offset``) or
        stiffness directions.
        """
        solution = self.solve(p, encoder_offset)
        model_dirs = [model_direction(d) if isinstance(d, str) else d for d in directions]
        states_d = self.collocation.sensitivities(solution, model_dirs)
        maps = solution.maps
        parts_derivative = maps.parts_derivative
        ias, derivative = self.observation.ias_derivative(
            solution.states,
            states_d,
            p,
            self.angles(encoder_offset),
            model_dirs,
            parts_derivative,
        )
        return by_phase(ias), by_phase(derivative)

    def stable(self, p: np.ndarray, encoder_offset: float = 0.0) -> bool:
        """Whether the orbit at ``p`` is stable (every Floquet multiplier inside the circle)."""
        return self.solve(p, encoder_offset).stable


def choose_substeps(model, ppr: int, form, tolerance: float = RESOLUTION_TOLERANCE):
    """The coarsest steps per line whose IAS refinement changes by less than ``tolerance``.

    For each candidate S the IAS at the model's nominal parameters is compared with the one
    at the next candidate; the error estimate of S is their rms difference (the five-stage
    scheme is of order 10, so the finer one's own error is a small part of it).

    Returns
    -------
    (substeps, error) : (int, float)
        The choice and its error estimate [rad/s rms].
    """
    p = model.nominal_parameters
    previous = None
    mean = None
    for substeps in _SUBSTEPS:
        prediction = PeriodicPrediction(model, ppr, substeps, form)
        ias = prediction.ias(p)
        if previous is not None:
            error = float(np.sqrt(np.mean((previous[1] - ias) ** 2)))
            if error <= tolerance * mean:
                return previous[0], error
        previous, mean = (substeps, ias), float(np.mean(ias))
    raise ValueError(
        f"the collocation did not resolve this model's IAS to {tolerance:g} of the mean speed "
        f"with up to {_SUBSTEPS[-1]} steps a line (the last refinement changed it by "
        f"{error:.3g} rad/s rms): lower the PPR's line spacing or check the model"
    )
