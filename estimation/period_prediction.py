"""The prediction over a planet fault's period, on one period of the planet where it can be.

With a planet tooth's fault and nothing fixed to the sun (no sun fault, no eccentricity, no
sun offset), the excitation repeats every ``Z_p`` mesh cycles (922.62 lines on the paper's
set): the orbit over the 19,375 lines the record is averaged on is 21 turns of one orbit.
:class:`PlanetPeriodPrediction` computes that orbit once, on a grid over one period
(:class:`planetias.model.period_collocation.PeriodCollocation`), and reads it at every line
of the long period by the collocation polynomials; where the parameters or the directions
hold a sun-fixed excitation (the ``planet fault and eccentricity`` candidate) it is the line
grid's over the whole period (:class:`.prediction.PeriodicPrediction`).

Both are the same collocation of the same equations, so a fit may move between them: the
period grid's resolution is chosen (:func:`choose_steps_per_line`) so that the two agree to
the line grid's own resolution (:data:`.prediction.RESOLUTION_TOLERANCE` of the mean
speed). Measured on the paper's set at a 0.25 planet loss: 7.8e-8 rad/s rms from the line
grid at three steps a line, 0.28 s for the IAS against the line grid's 7 s.
"""

from __future__ import annotations

import math

import numpy as np

from planetias.model.dynamics import PARAMETER_INDEX
from planetias.model.fault_timing import excitation_period
from planetias.model.period_collocation import PeriodCollocation

from .prediction import RESOLUTION_TOLERANCE, by_phase, meaningful, model_direction

__all__ = ["SUN_FIXED", "PlanetPeriodPrediction", "RepeatedPrediction", "choose_steps_per_line"]

SUN_FIXED = (
    "stiffness_loss",
    "eccentricity_a",
    "eccentricity_b",
    "eccentricity_offset_a",
    "eccentricity_offset_b",
)
"""Parameters whose excitation turns with the sun: nonzero, or a direction, they need the
long period's line grid."""

_REFINEMENTS = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0)
"""Steps a line of the period's grid tried, in units of the line grid's own (the polynomials
between the nodes are of order s + 1, the steps' ends of order 2 s)."""
_PROBE_LOSS = 0.9  # the largest loss a fit reaches (its bound is 1): the sharpest pulse


class PlanetPeriodPrediction:
    """The carrier IAS by phase over the long period, on one planet period where it can be.

    Parameters
    ----------
    full : PeriodicPrediction
        The line grid's prediction over the long period (lcm of the sun's and the planet's),
        of a model holding the planet's fault.
    steps_per_line : int, optional
        Steps of the planet period's grid per encoder line (default
        :func:`choose_steps_per_line`).

    Notes
    -----
    Stiffness directions (:class:`~planetias.model.affine_form.StiffnessDirection`) must move
    the planet's excitation only (a planet tooth's loss, as :func:`.starts.tooth_scores`
    gives them): they are taken as periodic over the planet's period.
    """

    def __init__(self, full, steps_per_line: int | None = None):
        self.full = full
        self.model, self.ppr, self.lines = full.model, full.ppr, full.lines
        self.observation = full.observation
        g = self.model.params.gearset
        self.period = excitation_period(g, sun=False, planet=True)
        line = 2.0 * math.pi / self.ppr
        self._line_angles = line * np.arange(self.lines + 1)
        self._per_period = math.ceil(self.period / line - 1e-9)
        if steps_per_line is None:
            steps_per_line, self.resolution_error = choose_steps_per_line(self)
        else:
            self.resolution_error = math.nan
        self.grid = self.period_grid(steps_per_line)
        self.evaluations = 0
        self._cache: tuple | None = None

    def period_grid(self, steps_per_line: int) -> PeriodCollocation:
        """The planet period's grid at ``steps_per_line``, read at the long period's lines."""
        if isinstance(steps_per_line, bool) or int(steps_per_line) != steps_per_line:
            raise ValueError(f"steps_per_line={steps_per_line!r} must be a positive integer")
        if steps_per_line < 1:
            raise ValueError(f"steps_per_line={steps_per_line!r} must be a positive integer")
        steps = int(steps_per_line) * self._per_period
        form = self.full.form
        return PeriodCollocation(self.model, self.period, steps, self._line_angles, form=form)

    @property
    def form(self):
        """The model's affine form (shared with the long period's line grid)."""
        return self.full.form

    @property
    def steps_per_line(self) -> int:
        """Steps of the planet period's grid per encoder line."""
        return self.grid.steps // self._per_period

    def on_period(self, p, directions=()) -> bool:
        """Whether ``p`` and ``directions`` leave the excitation periodic over the planet's
        period (nothing fixed to the sun is on, or moved)."""
        if any(float(p[PARAMETER_INDEX[name]]) != 0.0 for name in SUN_FIXED):
            return False
        return not any(isinstance(d, str) and d in SUN_FIXED for d in directions)

    def _solve(self, p, encoder_offset: float):
        key = (p.tobytes(), float(encoder_offset))
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        self.evaluations += 1
        offset = self.observation.grid_offset(encoder_offset)
        solution = self.grid.periodic(p, offset)
        self._cache = (key, (solution, offset))
        return solution, offset

    def ias(self, p: np.ndarray, encoder_offset: float = 0.0) -> np.ndarray:
        """Predicted IAS by phase (L,) [rad/s]; NaN as :meth:`.PeriodicPrediction.ias`."""
        p = np.asarray(p, dtype=float)
        if not self.on_period(p):
            return self.full.ias(p, encoder_offset)
        solution, offset = self._solve(p, encoder_offset)
        if not meaningful(solution):
            return np.full(self.lines, np.nan)
        states = self.grid.states(solution)
        return by_phase(self.observation.ias(states, p, offset + self._line_angles))

    def jacobian(self, p: np.ndarray, encoder_offset: float, directions) -> tuple:
        """``(ias, d ias / d direction)`` by phase: (L,), (L, D)."""
        p = np.asarray(p, dtype=float)
        if not self.on_period(p, directions):
            return self.full.jacobian(p, encoder_offset, directions)
        solution, offset = self._solve(p, encoder_offset)
        model_dirs = [model_direction(d) if isinstance(d, str) else d for d in directions]
        states = self.grid.states(solution)
        states_d = self.grid.sensitivities(solution, model_dirs)
        ias, derivative = self.observation.ias_derivative(
            states,
            states_d,
            p,
            offset + self._line_angles,
            model_dirs,
            solution.maps.parts_derivative,
        )
        return by_phase(ias), by_phase(derivative)

    def stable(self, p: np.ndarray, encoder_offset: float = 0.0) -> bool:
        """Whether the orbit at ``p`` is stable (a planet period's multipliers inside the
        circle are the long period's)."""
        p = np.asarray(p, dtype=float)
        if not self.on_period(p):
            return self.full.stable(p, encoder_offset)
        return self._solve(p, encoder_offset)[0].stable


def choose_steps_per_line(prediction: PlanetPeriodPrediction, tolerance=RESOLUTION_TOLERANCE):
    """The coarsest planet-period grid whose IAS refinement changes by less than
    ``tolerance`` of the mean speed, probed with a loss of 0.9 on planet 0's tooth 0 (the
    sharpest stiffness pulse a fit reaches; the error grows with the loss). The grids tried
    are 1 to 6 times as fine as the line grid's (:data:`_REFINEMENTS`).

    Returns
    -------
    (steps_per_line, error) : (int, float)
        The choice and its error estimate [rad/s rms].
    """
    p = np.array(prediction.model.nominal_parameters, dtype=float)
    p[PARAMETER_INDEX["planet_fault_loss"]] = _PROBE_LOSS
    for name in SUN_FIXED:
        p[PARAMETER_INDEX[name]] = 0.0
    offset = prediction.observation.grid_offset(0.0)
    angles = offset + prediction._line_angles
    previous = None
    tried = sorted({math.ceil(f * prediction.full.substeps) for f in _REFINEMENTS})
    for steps in tried:
        grid = prediction.period_grid(steps)
        solution = grid.periodic(p, offset)
        ias = prediction.observation.ias(grid.states(solution), p, angles)
        if previous is not None:
            error = float(np.sqrt(np.mean((previous[1] - ias) ** 2)))
            if error <= tolerance * float(np.mean(ias)):
                return previous[0], error
        previous = (steps, ias)
    raise ValueError(
        f"the planet period's grid did not resolve this model's IAS to {tolerance:g} of the "
        f"mean speed with up to {tried[-1]} steps a line (the last refinement "
        f"changed it by {error:.3g} rad/s rms)"
    )


class RepeatedPrediction:
    """A sun-periodic ``prediction`` read over ``lines`` (whole sun periods): its IAS and
    Jacobian repeated, for an orbit that does not change over the longer period."""

    def __init__(self, prediction, lines: int):
        self.repeats, rest = divmod(int(lines), prediction.lines)
        if rest:
            raise ValueError(f"{lines} lines are not whole sun periods of {prediction.lines}")
        self.prediction = prediction
        self.lines = int(lines)

    def ias(self, p, encoder_offset):
        """The IAS by phase over ``lines`` [rad/s]."""
        return np.tile(self.prediction.ias(p, encoder_offset), self.repeats)

    def jacobian(self, p, encoder_offset, directions):
        """``(ias, d ias / d direction)`` by phase over ``lines``."""
        ias, derivative = self.prediction.jacobian(p, encoder_offset, directions)
        return np.tile(ias, self.repeats), np.tile(derivative, (self.repeats, 1))
