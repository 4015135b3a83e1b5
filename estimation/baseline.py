"""A gearbox's own model from its healthy recordings: the structural values they can tell.

Condition monitoring judges a recording against the machine's own baseline, not against a
drawing: the model is tuned once from recordings in a known (healthy or accepted) state at a
few operating points. :class:`BaselineFitter` fits, jointly over every recording (one operating
point each, its load as given, its speed and encoder alignment fitted), the structural
values of :data:`planetias.model.structure.STRUCTURAL_VALUES` and the mesh damping ratio and
stiffness factor, each carried as the logarithm of its ratio to the scenario's value.

Which values it fits is decided by the recordings (:func:`select_identifiable`): at the
current estimate, the information each candidate carries beyond the operating points is
ranked by a column-pivoted QR of the weighted Jacobian, and a candidate is fitted only if,
with it, every fitted value is told to
:attr:`.baseline_inputs.BaselineSettings.identified_std` (relative standard deviation) or
better; the others stay at the scenario's value and the report says
why. Selection and fit alternate until the set no longer changes.

Every derivative is exact (:mod:`.prediction`, :meth:`planetias.model.affine_form.AffineForm.
structure_direction`): a further candidate costs one more source in the same linear
recursions, not an integration.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from planetias.model.affine_form import ANGLE, AffineForm
from planetias.model.dynamics import PARAMETER_INDEX, PlanetaryModel
from planetias.model.parameters import Condition
from planetias.model.planet_positions import (
    form_at,
    is_position_error,
    position_direction,
    position_error,
    position_error_names,
    position_planet,
    with_position_errors,
)
from planetias.model.structure import (
    STRUCTURAL_VALUES,
    structural_value,
    structure_at,
    structure_derivative,
    with_structural_values,
)

from .baseline_inputs import MAX_RATIO, PARAMETER_CANDIDATES, BaselineRecord, BaselineSettings
from .baseline_outcome import baseline_result
from .baseline_positions import POSITION_BOUND, describe_std, held_unless_required, position_scale
from .baseline_result import BaselineResult
from .baseline_selection import classify
from .fit import solve
from .prediction import PeriodicPrediction
from .preparation import FACTOR_GRID, FACTOR_RANGE, check_gear_set, coarse_search, model_floor
from .recording_quality import RecordingError, assess_recording
from .settings import ADEQUACY_THRESHOLD

__all__ = ["BaselineFitter"]

log = logging.getLogger(__name__)


@dataclass
class _Record:
    """A prepared recording: its phase means, weights and current operating point."""

    source: str
    load: float
    average: object
    weights: np.ndarray
    noise: float
    speed: float
    offset: float = 0.0
    reference_speed: float = 0.0

    def __post_init__(self) -> None:
        self.reference_speed = self.speed


class BaselineFitter:
    """The baseline machinery of one scenario's gear set.

    Parameters
    ----------
    parameters : PlanetaryModelParameters
        The scenario's gearbox (its condition is ignored: the recordings are healthy).
    simulation : SimulationSettings
        Its integrator settings (the model floor's reference simulation).
    ppr : int
        Encoder lines per revolution [-].
    settings : BaselineSettings, optional
    """

    def __init__(self, parameters, simulation, ppr: int, settings=None):
        self.settings = settings or BaselineSettings()
        if not isinstance(self.settings, BaselineSettings):
            raise TypeError(f"settings={settings!r} must be a BaselineSettings")
        self.parameters = dataclasses.replace(parameters, condition=Condition())
        self.model = PlanetaryModel(self.parameters)
        self.form = AffineForm(self.model)
        self.simulation = simulation
        self.ppr = int(ppr)
        self.prediction = PeriodicPrediction(self.model, self.ppr, form=self.form)
        self.substeps = self.prediction.substeps
        self.lines = self.prediction.lines
        self.candidates, self.absent = self._candidates()
        self._predictions: dict = {}
        self.evaluations = 0

    def _candidates(self) -> tuple[tuple, dict]:
        """The candidates that enter this model, and why the others cannot be tuned."""
        wanted = self.settings.candidates
        names = (
            list(wanted)
            if wanted is not None
            else [
                *PARAMETER_CANDIDATES,
                *(v.name for v in STRUCTURAL_VALUES),
                *(
                    position_error_names(self.parameters.gearset.planets)
                    if self.settings.positions
                    else ()
                ),
            ]
        )
        kept, absent = [], {}
        for name in names:
            if is_position_error(name):
                position_planet(name, self.parameters.gearset.planets)  # ValueError: not here
                kept.append(name)
                continue
            if name in PARAMETER_CANDIDATES:
                value = float(self.model.nominal_parameters[PARAMETER_INDEX[name]])
                if value > 0:
                    kept.append(name)
                else:
                    absent[name] = "zero in the scenario (a ratio of zero cannot be scaled)"
                continue
            value = structural_value(name).get(self.parameters)
            if not (math.isfinite(value) and value > 0):
                absent[name] = f"{value:g} in the scenario: rigid, free or absent, not tunable"
                continue
            try:
                ds = structure_derivative(self.model, self.parameters, name)
            except ValueError as error:
                absent[name] = str(error)
                continue
            if not np.any(ds):
                absent[name] = "does not enter this model (its balance and coordinates)"
                continue
            kept.append(name)
        return tuple(kept), absent

    # -- the model at given values ------------------------------------------------------
    def scenario_value(self, name: str) -> float:
        """A candidate's value in the scenario [SI]."""
        if name in PARAMETER_CANDIDATES:
            return float(self.model.nominal_parameters[PARAMETER_INDEX[name]])
        if is_position_error(name):
            return position_error(self.parameters, name)
        return structural_value(name).get(self.parameters)

    def parameters_at(self, values: dict):
        """The scenario's parameters with the structural ``values`` [SI] (and the mesh
        damping and stiffness factor, where given) in place."""
        positions = {k: v for k, v in values.items() if is_position_error(k)}
        structural = {
            k: v for k, v in values.items() if k not in PARAMETER_CANDIDATES and k not in positions
        }
        params = with_structural_values(self.parameters, structural)
        if positions:
            params = with_position_errors(params, positions)
        if "mesh_damping_ratio" in values:
            damping = dataclasses.replace(params.damping, mesh=float(values["mesh_damping_ratio"]))
            params = dataclasses.replace(params, damping=damping)
        if "mesh_stiffness_factor" in values:
            stiffness = dataclasses.replace(
                params.stiffness, factor=float(values["mesh_stiffness_factor"])
            )
            params = dataclasses.replace(params, stiffness=stiffness)
        return params

    def _prediction_at(self, params) -> PeriodicPrediction:
        positions = params.gearset.planet_position_errors
        key = (*(v.get(params) for v in STRUCTURAL_VALUES), positions)
        if key not in self._predictions:
            if len(self._predictions) > 8:
                self._predictions.clear()
            if positions == self.parameters.gearset.planet_position_errors:
                form = self.form.at_structure(structure_at(self.model, params))
            else:  # the planets moved: the excitation's phases too (no mesh model rebuilt)
                form = form_at(self.form, params)
            self._predictions[key] = PeriodicPrediction(
                self.model, self.ppr, self.substeps, form=form
            )
        return self._predictions[key]

    def _p(self, record: _Record, values: dict) -> np.ndarray:
        p = self.model.nominal_parameters.copy()
        p[PARAMETER_INDEX["input_speed"]] = record.speed
        p[PARAMETER_INDEX["load_torque"]] = record.load
        for name in PARAMETER_CANDIDATES:
            if name in values:
                p[PARAMETER_INDEX[name]] = values[name]
        return p

    # -- the recordings ----------------------------------------------------------------
    def prepare(self, records) -> list[_Record]:
        """Check and average every recording; the start of its operating point."""
        from planetias.model.orders import characteristic_orders

        g = self.parameters.gearset
        orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
        floor = model_floor(self.prediction, self.simulation)
        prepared = []
        coarse = PeriodicPrediction(self.model, self.ppr, substeps=1, form=self.form)
        for record in records:
            if not isinstance(record, BaselineRecord):
                raise TypeError(f"record={type(record).__name__} must be a BaselineRecord")
            data = record.data
            if data.ppr != self.ppr:
                raise ValueError(f"{data.source}: ppr={data.ppr}, the scenario's {self.ppr}")
            if self.settings.remove_drift:
                data, _ = data.without_drift(self.lines)
            check_gear_set(self.model, self.ppr, self.lines, data)
            quality = assess_recording(data, self.lines, orders.sun_fault, orders.mesh)
            if quality.periods < 2:
                raise RecordingError(
                    f"{data.source}: {quality.periods:.3g} excitation periods; a baseline "
                    "needs at least 2 to tell the noise from the gears",
                    quality,
                )
            noise = max(quality.noise_rms, 1e-12 * quality.mean_speed)
            speed = float(data.speed.mean()) * self.model.ratio
            reference = dict(
                zip(
                    [*PARAMETER_INDEX],
                    self.model.nominal_parameters,
                    strict=True,
                ),
                input_speed=speed,
                load_torque=record.load_torque,
                encoder_offset=0.0,
            )
            factors = np.geomspace(1.0 / FACTOR_RANGE, FACTOR_RANGE, FACTOR_GRID)
            shift, _, _ = coarse_search(coarse, data, reference, factors)
            if shift:
                data = dataclasses.replace(data, end_line=data.end_line + shift)
            average = data.periodic_average(self.lines)
            weights = average.weights(noise, floor)
            prepared.append(
                _Record(data.source, float(record.load_torque), average, weights, noise, speed)
            )
        self.floor = floor
        return prepared

    # -- residuals and Jacobian ----------------------------------------------------------
    def _unpack(self, tuned, theta, records) -> dict:
        values = {}
        scale = position_scale(self.settings.prior_std)
        for name, u in zip(tuned, theta[: len(tuned)], strict=True):
            if is_position_error(name):  # additive (:mod:`.baseline_positions`)
                values[name] = self.scenario_value(name) + u * scale
            else:
                values[name] = self.scenario_value(name) * math.exp(u)
        rest = theta[len(tuned) :]
        for r, record in enumerate(records):
            record.speed = record.reference_speed * (1.0 + 1e-3 * rest[2 * r])
            record.offset = rest[2 * r + 1] * (2.0 * math.pi / self.ppr)
        return values

    def residuals(self, tuned, theta, records) -> np.ndarray:
        """Weighted residuals of every recording, stacked [-]."""
        values = self._unpack(tuned, theta, records)
        params = self.parameters_at(values)
        prediction = self._prediction_at(params)
        out = []
        for record in records:
            predicted = prediction.ias(self._p(record, values), record.offset)
            out.append(record.weights * (predicted - record.average.mean))
        self.evaluations += 1
        return np.concatenate(out)

    def jacobian(self, tuned, theta, records, extra=()) -> np.ndarray:
        """``d residuals / d theta``, exact; ``extra`` candidates' columns appended (their
        log-ratio, at zero change)."""
        values = self._unpack(tuned, theta, records)
        params = self.parameters_at(values)
        prediction = self._prediction_at(params)
        form = prediction.collocation.form
        shared = [*tuned, *extra]
        n_shared, n_rec = len(shared), len(records)
        lines = self.lines
        jac = np.zeros((lines * n_rec, n_shared + 2 * n_rec))
        structural = {
            n: structure_derivative(self.model, params, n)
            for n in shared
            if n not in PARAMETER_CANDIDATES and not is_position_error(n)
        }
        scale = position_scale(self.settings.prior_std)
        for r, record in enumerate(records):
            p = self._p(record, values)
            directions = []
            for name in shared:
                if name in PARAMETER_CANDIDATES:
                    directions.append(name)
                elif is_position_error(name):
                    directions.append(position_direction(form, p, name, params))
                else:
                    directions.append(form.structure_direction(name, p, structural[name]))
            directions += ["input_speed", ANGLE]
            _, d = prediction.jacobian(p, record.offset, directions)
            rows = slice(r * lines, (r + 1) * lines)
            for j, name in enumerate(shared):
                if is_position_error(name):  # per unit of its coordinate
                    jac[rows, j] = d[:, j] * scale
                    continue
                value = values.get(name, self.scenario_value(name))
                jac[rows, j] = d[:, j] * value  # per unit of the log-ratio
            jac[rows, n_shared + 2 * r] = d[:, n_shared] * 1e-3 * record.reference_speed
            jac[rows, n_shared + 2 * r + 1] = d[:, n_shared + 1] * (2.0 * math.pi / self.ppr)
            jac[rows] *= record.weights[:, None]
        return jac

    def prior_rows(self, tuned, theta) -> np.ndarray:
        """The prior's residuals: each fitted log-ratio over the prior's deviation [-]."""
        return np.asarray(theta[: len(tuned)], dtype=float) / self.settings.prior_std

    # -- the fit -----------------------------------------------------------------------
    def fit(self, records, progress=None) -> BaselineResult:
        """Tune the model to healthy ``records`` (a sequence of :class:`BaselineRecord`).

        ``progress(stage, iteration, cost)`` after every Jacobian evaluation.
        """
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api="blas"):
            return self._fit(list(records), progress)

    def _classify(self, tuned, theta, records) -> dict:
        others = tuple(n for n in self.candidates if n not in tuned)
        jac = self.jacobian(tuned, theta, records, extra=others)
        names = (*tuned, *others)
        s = self.settings
        shown = {
            n: (lambda std: describe_std(std, s.prior_std)) for n in names if is_position_error(n)
        }
        return classify(jac, names, len(names), s.prior_std, s.identified_std, shown)

    def _fit(self, records, progress) -> BaselineResult:
        began = time.perf_counter()
        if not records:
            raise ValueError("a baseline needs at least one recording")
        prepared = self.prepare(records)
        rest = np.zeros(2 * len(prepared))
        verdict = self._classify((), rest, prepared)  # at the scenario's values
        free = tuple(n for n in self.candidates if verdict["classes"][n] != "held")
        theta = np.concatenate([np.zeros(len(free)), rest])
        iterations = 0
        for stage in range(self.settings.rounds):
            outcome = self._solve(free, theta, prepared, progress, f"fit {stage + 1}")
            iterations += outcome.iterations
            verdict = self._classify(free, outcome.theta, prepared)
            newly = tuple(
                n for n in self.candidates if n not in free and verdict["classes"][n] != "held"
            )
            log.info(
                "baseline fit %d: %d values fitted, %d more informed",
                stage + 1,
                len(free),
                len(newly),
            )
            if not newly:
                break
            theta = np.concatenate(
                [outcome.theta[: len(free)], np.zeros(len(newly)), outcome.theta[len(free) :]]
            )
            free = (*free, *newly)
        fitted = outcome
        free, outcome, verdict = held_unless_required(
            self, free, outcome, prepared, verdict, progress
        )
        if outcome is not fitted:  # refitted without the planets' positions
            iterations += outcome.iterations
        return baseline_result(
            self, free, outcome, prepared, verdict, iterations, time.perf_counter() - began
        )

    def _solve(self, tuned, theta0, records, progress, stage):
        n = len(tuned)
        position_bound = POSITION_BOUND / position_scale(self.settings.prior_std)
        bounds = [position_bound if is_position_error(t) else math.log(MAX_RATIO) for t in tuned]
        rest = np.tile([-500.0, -0.5 * self._cycle_lines()], len(records))
        lower = np.concatenate([-np.asarray(bounds, dtype=float), rest])
        upper = -lower
        outer = self

        class _Problem:
            def bounds(self_inner):
                return lower, upper

        class _Residuals:
            problem = _Problem()

            def residuals(self_inner, theta):
                data = outer.residuals(tuned, theta, records)
                return np.concatenate([data, outer.prior_rows(tuned, theta)])

            def jacobian(self_inner, theta):
                jac = outer.jacobian(tuned, theta, records)
                prior = np.zeros((n, jac.shape[1]))
                prior[:, :n] = np.eye(n) / outer.settings.prior_std
                return np.vstack([jac, prior])

        callback = None
        if progress is not None:

            def callback(iteration, cost):
                progress(stage, iteration, cost)

        # converged on the chi-square a model at the noise ends near, not on the start's:
        # from the scenario's values the start is 200 times it (the realistic gearbox P's,
        # benchmarks/baseline.py), and the start's rule crept 60 iterations at 0.02 a step
        expected = self.lines * len(records) + n
        # the trust region's units, by measurement (docs/performance.md section 9): with
        # the planets' positions among the values, their prior's units first (x_scale 1;
        # scaled by the Jacobian's columns the realistic gearbox P crept 62 Jacobians where
        # these take 34, and R ended with its pin 4.2 deviations off), the columns' where
        # that fit stops unconverged or far from the noise (the paper's gearbox B did, at 11
        # and 21 times it); without positions the columns' alone (in prior units the
        # paper's gearbox A crept along its exchangeable pair, unconverged at 60)
        problem = _Residuals()
        if not any(is_position_error(t) for t in tuned):
            return solve(problem, theta0, self.settings.solver, callback, "jac", expected=expected)
        first = solve(problem, theta0, self.settings.solver, callback, 1.0, expected=expected)
        if first.converged and 2.0 * first.cost <= ADEQUACY_THRESHOLD**2 * expected:
            return first
        log.info("baseline %s: refitted in the Jacobian's units (%s)", stage, first.message)
        other = solve(problem, theta0, self.settings.solver, callback, "jac", expected=expected)
        kept = min((first, other), key=lambda o: (not o.converged, o.cost))
        return dataclasses.replace(kept, iterations=first.iterations + other.iterations)

    def _cycle_lines(self) -> float:
        """Encoder lines in one mesh cycle [-]."""
        return self.ppr / self.parameters.gearset.ring_teeth
