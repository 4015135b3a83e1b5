"""From a recording to the gearbox's condition: fits, model selection, estimates.

The sequence (periodic mode; the multiple-shooting mode refits each candidate on the whole
record afterwards):

1. the recording's quality (:func:`.recording_quality.assess_recording`): too short or too
   noisy stops here, with the figures behind it; a recording of another gear set is refused;
2. the start: speed from the mean IAS, the whole-line alignment, the mesh stiffness factor and
   the load by a coarse search (:func:`.preparation.coarse_search`);
3. the candidates, each fitted from the ones before it (:class:`.candidates.Ladder`);
4. the verdict by BIC (:mod:`.selection`), the adequacy of the best candidate against the
   recording's noise, the estimates with their uncertainty and what the carrier cannot tell
   (:mod:`.reporting`).

The scenario gives the gear set and the operating point; its condition is ignored (the model
is built healthy, the fault and the eccentricity being its symbolic parameters), so every fit
starts from the wrong place and the recording decides.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time

import numpy as np

from planetias.model.affine_form import AffineForm
from planetias.model.dynamics import PARAMETER_NAMES, PlanetaryModel
from planetias.model.fault_timing import excitation_lines
from planetias.model.orders import characteristic_orders
from planetias.model.parameters import Condition

from .baseline_fold import TunedUncertainty, change_text, explaining_values, fold_tuned
from .candidates import Ladder
from .data import MeasuredIAS
from .eccentricity_mechanism import carrier_is_symmetric, default_mechanism, mechanism
from .floor_selection import at_its_floor, kept_at_the_floor, simplest_at_its_floor
from .period_prediction import PlanetPeriodPrediction
from .planet_candidates import planet_estimates, planet_outcome
from .position_labels import check_branches, identify_over_labellings
from .prediction import PeriodicPrediction
from .preparation import FACTOR_GRID, FACTOR_RANGE, check_gear_set, coarse_search, model_floor
from .recording_quality import RecordingError, assess_recording
from .reporting import adequacy, condition_estimates, symmetry_of
from .result import ConvergenceError, IdentificationResult
from .ring_candidates import (
    RING_VERDICTS,
    RingLadder,
    RingOutcome,
    cannot_win,
    ring_estimates,
    sun_fits_over,
)
from .selection import compare
from .settings import INCONCLUSIVE, IdentificationSettings

__all__ = ["Identifier", "identify"]

log = logging.getLogger(__name__)

OTHER_GEAR_VERDICTS = {
    **RING_VERDICTS,
    "planet fault": "localized fault",
    "planet fault and eccentricity": "both",
}
"""The verdict each ring or planet candidate stands for."""

RESULT_NOTES = (
    "position_labels",
    "ring_candidates",
    "planet_candidates",
    "fault_planet",
    "floor_selection",
    "severe_fault",
    "severe_ring_fault",
    "severe_planet_fault",
)
"""The notes an identification result keeps (what was fitted beside the sun's candidates)."""


class Identifier:
    """The identification machinery of one gear set and operating point, built once.

    Parameters
    ----------
    parameters : PlanetaryModelParameters
        The gear set, shafts, damping, operating point; the condition is ignored.
    simulation : SimulationSettings
        The scenario's integrator and tolerances (the model floor's reference simulation).
    ppr : int
        Encoder lines per revolution [-].
    settings : IdentificationSettings, optional
    baseline : TunedUncertainty, optional
        The tuned values of the baseline the scenario came from: their uncertainty is
        folded into every interval (:func:`.baseline_fold.fold_tuned`).
    """

    def __init__(self, parameters, simulation, ppr: int, settings=None, baseline=None):
        self.settings = settings or IdentificationSettings()
        if baseline is not None and not isinstance(baseline, TunedUncertainty):
            raise TypeError(f"baseline={baseline!r} must be a TunedUncertainty")
        check_branches(baseline, parameters.gearset.planets)
        self.baseline = baseline
        if not isinstance(self.settings, IdentificationSettings):
            raise TypeError(f"settings={settings!r} must be an IdentificationSettings")
        healthy = dataclasses.replace(parameters, condition=Condition())
        self.model = PlanetaryModel(healthy)
        self.simulation = simulation
        self.ppr = int(ppr)
        self.prediction = PeriodicPrediction(self.model, self.ppr)
        self.lines = self.prediction.lines
        g = parameters.gearset
        self.orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
        self.symmetry = symmetry_of(g)
        self.mechanism = mechanism(
            self.settings.eccentricity_model or default_mechanism(parameters)
        )
        self.carrier_symmetric = carrier_is_symmetric(parameters)
        self._floor: float | None = None
        self._coarse: PeriodicPrediction | None = None
        self._gear_predictions: dict = {}

    @property
    def phase_period_deg(self) -> float:
        """The eccentricity phase is told apart modulo this [deg] (360 when the carrier's
        asymmetry fixes a first-order offset's phase)."""
        if self.mechanism.first_order and not self.carrier_symmetric:
            return 360.0
        return self.symmetry.phase_period_deg

    @property
    def floor(self) -> float:
        """The model's numerical floor [rad/s rms] (:func:`.preparation.model_floor`)."""
        if self._floor is None:
            self._floor = model_floor(self.prediction, self.simulation)
            log.info("model floor: %.3g rad/s rms", self._floor)
        return self._floor

    def gear_prediction(self, gear: str) -> PeriodicPrediction:
        """The prediction over the excitation period of a fault on ``gear`` (``ring`` or
        ``planet``) beside the sun's, with a model that holds that fault, at the sun
        prediction's resolution (the planet's on one planet period where it can be:
        :mod:`.period_prediction`); built once (ValueError: not a whole number of lines)."""
        if gear not in self._gear_predictions:
            g = self.model.params.gearset
            lines = excitation_lines(g, self.ppr, sun=True, **{gear: True})
            model = PlanetaryModel(self.model.params, fault_locations=(gear,))
            prediction = PeriodicPrediction(
                model, self.ppr, self.prediction.substeps, AffineForm(model), lines=lines
            )
            if gear == "planet":  # on one planet period wherever nothing turns with the sun
                prediction = PlanetPeriodPrediction(prediction)
            self._gear_predictions[gear] = prediction
        return self._gear_predictions[gear]

    def reference(self, data: MeasuredIAS) -> dict:
        """The starting values: healthy, speed from the mean IAS, the scenario's load."""
        ref = dict(zip(PARAMETER_NAMES, self.model.nominal_parameters, strict=True))
        ref["input_speed"] = float(data.speed.mean()) * self.model.ratio
        ref.update(encoder_offset=0.0, ias_offset=0.0)
        return ref

    def _start(self, data: MeasuredIAS, ref: dict):
        """The coarse search's start on a one-step-a-line grid (its error, 4e-5 rad/s on the
        paper's set, is far below what a wrong factor or load makes)."""
        if self._coarse is None:
            form = self.prediction.collocation.form
            self._coarse = PeriodicPrediction(self.model, self.ppr, substeps=1, form=form)
        nuisance = self.settings.nuisance
        factors = None
        if "mesh_stiffness_factor" in nuisance:
            factors = np.geomspace(1.0 / FACTOR_RANGE, FACTOR_RANGE, FACTOR_GRID)
        shift, factor, load = coarse_search(self._coarse, data, ref, factors)
        if "encoder_offset" not in nuisance:
            shift = 0
        ref = dict(ref, mesh_stiffness_factor=factor)
        if load > 0:
            ref["load_torque"] = load
        return shift, ref, {"line_shift": shift, "mesh_stiffness_factor": factor, "load": load}

    def identify(self, data: MeasuredIAS, progress=None) -> IdentificationResult:
        """Identify the condition behind a recording (:meth:`_identify`).

        The linear algebra runs on one BLAS thread: its matrices are small (30 x 30 a step),
        and a second thread doubled the CPU time without shortening the wall time (5.1 s
        against 5.0 s, 9.0 CPU s against 5.1; docs/performance.md section 3).
        """
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api="blas"):
            result = self._identify(data, progress)
            return identify_over_labellings(self, data, result, progress)

    def _identify(self, data: MeasuredIAS, progress=None) -> IdentificationResult:
        """Identify the condition behind a recording.

        Parameters
        ----------
        data : MeasuredIAS
            The recording's IAS (its ``ppr`` must be this identifier's).
        progress : callable, optional
            ``progress(candidate, iteration, cost)`` after every Jacobian evaluation.

        Raises
        ------
        RecordingError
            Too short, too noisy, or of another gear set (``error.quality`` has the figures).
        ConvergenceError
            The selected candidate's fit did not converge (``error.fit`` has its last iterate).
        """
        began = time.perf_counter()
        if not isinstance(data, MeasuredIAS):
            raise TypeError(f"data={type(data).__name__} must be a MeasuredIAS")
        if data.ppr != self.ppr:
            raise ValueError(f"the recording has ppr={data.ppr}, the identifier {self.ppr}")
        s = self.settings
        raw, drift = data, math.nan
        if s.remove_drift and s.mode == "periodic":
            data, drift = data.without_drift(self.lines)
        check_gear_set(self.model, self.ppr, self.lines, data)
        quality = assess_recording(data, self.lines, self.orders.sun_fault, self.orders.mesh)
        if not quality.identifiable:
            raise RecordingError(f"{data.source}: {quality.reason}", quality)
        noise = max(quality.noise_rms, 1e-12 * quality.mean_speed)
        shift, ref, search = self._start(data, self.reference(data))
        log.info("coarse search: %s", search)
        if shift:
            data = dataclasses.replace(data, end_line=data.end_line + shift)
            raw = dataclasses.replace(raw, end_line=raw.end_line + shift)
        average = data.periodic_average(self.lines)
        floor = self.floor
        ladder = Ladder(self, average, noise, floor, ref, progress)
        fits, notes = ladder.fit_all()
        notes.update(coarse_search=search, speed_drift_percent=drift, line_shift=shift)
        if s.mode == "multiple_shooting":
            from .shooting import refit_on_record

            fits, notes["curves"] = refit_on_record(self, raw, fits, noise, floor, progress)
        if self.baseline is not None:
            fits = {
                k: fold_tuned(self, f, self.baseline, average, noise, floor)
                for k, f in fits.items()
            }
        ring = self._ring(data, fits, noise, floor, notes, progress)
        planet = None
        if self.settings.mode == "periodic" and "planet" in self.settings.fault_gears:
            planet = planet_outcome(self, data, fits, noise, floor, notes)
        if self.baseline is not None:  # the ring's and planet's fits over their own periods
            ring = ring and dataclasses.replace(ring, fits=self._folded(ring.ladder, ring.fits))
            planet = planet and dataclasses.replace(
                planet, fits=self._folded(planet.ladder, planet.fits)
            )
        return self._conclude(fits, quality, notes, began, average, floor, ring, planet)

    def _folded(self, ladder, fits: dict) -> dict:
        """``fits`` of ``ladder`` (a ring's or a planet's, over its own period) with the
        baseline's uncertainty in their covariance (:func:`.baseline_fold.fold_tuned`)."""
        return {
            k: fold_tuned(
                self,
                f,
                self.baseline,
                ladder.average,
                ladder.noise,
                ladder.floor,
                ladder.prediction,
            )
            for k, f in fits.items()
        }

    def _ring(self, data, fits, noise, floor, notes, progress):
        """The ring's candidates (:mod:`.ring_candidates`), or None with the reason in
        ``notes['ring_candidates']``."""
        if self.settings.mode != "periodic" or "ring" not in self.settings.fault_gears:
            notes["ring_candidates"] = "not fitted: " + (
                "the multiple-shooting mode fits the sun's candidates only"
                if self.settings.mode != "periodic"
                else "not asked for (fault_gears)"
            )
            return None
        try:
            ladder = RingLadder(self, data, noise, floor, progress)
        except ValueError as error:
            notes["ring_candidates"] = f"not fitted: {error}"
            return None
        rescored = sun_fits_over(self, fits, ladder.average, ladder.noise, floor)
        healthy = rescored["healthy"]
        if not healthy.converged:
            notes["ring_candidates"] = "not fitted: the healthy fit did not converge"
            return None
        scores = ladder.scores(healthy)
        notes["ring_tooth_scores"] = {sc.tooth: sc.chi2_decrease for sc in scores}
        criterion = self.settings.criterion
        gain = scores[0].chi2_decrease
        gains = {"healthy": gain, "eccentricity": gain}
        beside = ""
        ecc = rescored.get("eccentricity")
        if (
            ecc is not None
            and ecc.converged
            and cannot_win(rescored, {"healthy": gain}, criterion)
            and not cannot_win(rescored, gains, criterion)
        ):  # only beside the eccentricity could it win: scored there, its own base
            scores_e = ladder.scores(ecc)
            notes["ring_tooth_scores_beside_eccentricity"] = {
                sc.tooth: sc.chi2_decrease for sc in scores_e
            }
            gains["eccentricity"] = scores_e[0].chi2_decrease
            beside = (
                f", and beside the eccentricity fit the best ({scores_e[0].tooth}) by "
                f"{scores_e[0].chi2_decrease:.4g}"
            )
        if cannot_win(rescored, gains, criterion):
            notes["ring_candidates"] = (
                f"not fitted: the best ring tooth ({scores[0].tooth}) would lower chi-square by "
                f"{gain:.4g} (linearised){beside}, too little for a ring fault to beat the "
                "sun's candidates"
            )
            return None
        ring_fits = ladder.fit_ring(rescored, scores, notes)
        notes["ring_candidates"] = f"fitted over the ring's period of {ladder.lines} lines"
        notes["gears_fitted"] = (*notes.get("gears_fitted", ("sun",)), "ring")
        return RingOutcome(ladder, rescored, ring_fits)

    def _conclude(
        self, fits, quality, notes, began, average, floor, ring=None, planet=None
    ) -> IdentificationResult:
        criterion = self.settings.criterion
        if not any(f.converged for f in fits.values()):
            closest = min(fits.values(), key=lambda f: f.chi_square)
            raise ConvergenceError(
                f"no candidate fit converged (the closest, {closest.candidate}: "
                f"{closest.message}); nothing can be selected",
                closest,
                fits,
            )
        verdict, evidence = compare(fits, criterion)
        # a fit that stopped short, where what its last step promised beats the selected
        # one's criterion, might have won: then the selection cannot be trusted
        scores = {e.candidate: getattr(e, criterion) for e in evidence}
        for fit in fits.values():
            if fit.converged:
                continue
            count = len(fit.unknowns) + (fit.fault_tooth is not None)
            penalty = 2.0 * count if criterion == "aic" else count * math.log(fit.n_samples)
            reach = min(fit.chi_square, fit.promised_chi_square)
            if penalty + reach < scores[verdict]:
                raise ConvergenceError(
                    f"the {fit.candidate} fit did not converge ({fit.message}); the model "
                    "selection cannot be trusted",
                    fit,
                    fits,
                )
        best = verdict
        verdict, at_floor = simplest_at_its_floor(
            self, verdict, fits, average, quality.noise_rms, floor, notes
        )
        evidence = kept_at_the_floor(evidence, best, verdict)
        gear = "sun" if verdict in ("localized fault", "both") else None
        other = self._other_gear(ring, planet, fits, notes)
        if other is not None:
            return self._conclude_gear(*other, quality, notes, began, floor)
        if ring is not None:
            fits = {**fits, **ring.fits}
        if planet is not None:
            fits = {**fits, **planet.fits}
        selected = fits[verdict]
        judged, floor = at_floor.get(verdict) or at_its_floor(
            self, selected, average, quality.noise_rms, floor
        )
        fit_quality = adequacy(judged, quality, floor, self.settings.adequacy_threshold)
        explanations = ()
        if not fit_quality.adequate:
            fit_quality, explanations = self._explained(fit_quality, selected, average, quality)
        estimates = condition_estimates(self, verdict, fits, notes)
        curves = (notes.get("curves") or {}).get(verdict) or self._curves(selected, average)
        return self._result(
            verdict, verdict, gear, fits, evidence, estimates, curves, fit_quality, quality,
            notes, began, notes.get("tooth_scores", {}), explanations,
        )  # fmt: skip

    def _other_gear(self, ring, planet, fits, notes):
        """The ring's or the planet's selected candidate, where one beats the sun's on its
        own observation (the larger margin where both do): ``(gear, name, selected,
        evidence, fits, estimates, curves)``, else None."""
        options = []
        if ring is not None:
            name, evidence = compare({**ring.rescored, **ring.fits}, self.settings.criterion)
            if name in ring.fits:
                options.append(("ring", name, ring.fits[name], evidence, ring.ladder))
        if planet is not None and planet.selected:
            options.append(("planet", planet.verdict, planet.fit, planet.evidence, planet.ladder))
        if not options:
            return None

        def margin(option):
            return min(e.delta_bic for e in option[3] if e.candidate in fits)

        gear, name, selected, evidence, ladder = max(options, key=margin)
        if gear == "ring":
            estimates = ring_estimates(self, name, ring, notes)
        else:
            estimates = planet_estimates(self, planet, notes)
        extra = dict(ring.fits) if ring is not None else {}
        if planet is not None:
            extra.update(planet.fits)
        curves = self._curves(selected, ladder.average, ladder.prediction)
        return gear, name, selected, evidence, {**fits, **extra}, estimates, curves

    def _conclude_gear(
        self, gear, name, selected, evidence, fits, estimates, curves, quality, notes, began, floor
    ):
        """The result where a ring's or a planet's candidate is selected (:meth:`_conclude`)."""
        fit_quality = adequacy(selected, quality, floor, self.settings.adequacy_threshold)
        return self._result(
            OTHER_GEAR_VERDICTS[name], name, gear, fits, evidence, estimates, curves,
            fit_quality, quality, notes, began, notes.get(f"{gear}_tooth_scores", {}),
        )  # fmt: skip

    def _result(
        self, verdict, name, gear, fits, evidence, estimates, curves, fit_quality, quality,
        notes, began, tooth_scores, explanations=(),
    ) -> IdentificationResult:  # fmt: skip
        """The result of the selected candidate ``name`` (standing for ``verdict``, its fault
        on ``gear``), inconclusive where it is not adequate."""
        selected = fits[name]
        return IdentificationResult(
            verdict=verdict if fit_quality.adequate else INCONCLUSIVE,
            criterion=self.settings.criterion,
            estimates=estimates,
            selected=selected,
            fits=fits,
            evidence=evidence,
            quality=quality,
            symmetry=self.symmetry,
            mode=self.settings.mode,
            iterations=sum(f.iterations for f in fits.values()),
            seconds=time.perf_counter() - began,
            residual_rms=selected.residual_rms,
            fit_curves=curves,
            tooth_scores=tooth_scores,
            alternatives=tuple(selected.alternatives()),
            line_shift=notes.get("line_shift", 0),
            adequacy=fit_quality,
            best_candidate=name,
            speed_drift_percent=notes.get("speed_drift_percent", math.nan),
            eccentricity_model=self.mechanism.name,
            baseline=None if self.baseline is None else self.baseline.as_dict(),
            explanations=explanations,
            fault_gear=gear if fit_quality.adequate else None,
            gears_fitted=tuple(notes.get("gears_fitted", ("sun",))),
            notes={k: v for k, v in notes.items() if k in RESULT_NOTES},
        )

    def _explained(self, fit_quality, fit, average, quality):
        """The adequacy with the structural values that would explain the residual named."""
        noise = max(quality.noise_rms, 1e-12 * quality.mean_speed)
        try:
            rows = explaining_values(self, fit, average, noise, fit_quality.model_floor)
        except (ValueError, np.linalg.LinAlgError) as error:  # an unstable orbit, say
            log.info("no explanation of the residual: %s", error)
            return fit_quality, ()
        excess = fit_quality.chi_square - fit_quality.dof
        told = [
            f"{r['name']} (a change of {change_text(r)} lowers chi-square by "
            f"{r['chi_square_gain']:.4g})"
            for r in rows
            if r["chi_square_gain"] > 0.1 * max(excess, 1.0)
        ]
        if not told:
            return fit_quality, tuple(rows)
        tuned = "" if self.baseline is None else " (tuned or not)"
        message = (
            f"{fit_quality.message}. Of the structural values{tuned}, freeing "
            f"{'; '.join(told)} would explain most of the {excess:.4g} of chi-square above "
            "the noise's: tune them from healthy recordings (planetias baseline)"
        )
        return dataclasses.replace(fit_quality, message=message), tuple(rows)

    def _curves(self, fit, average, prediction=None) -> dict:
        prediction = self.prediction if prediction is None else prediction
        p = np.array([fit.values[n] for n in PARAMETER_NAMES])
        predicted = prediction.ias(p, fit.values["encoder_offset"]) + fit.values["ias_offset"]
        angle = 2.0 * math.pi * np.arange(prediction.lines) / self.ppr
        held = average.counts > 0  # a record shorter than the period reaches some phases
        return {
            "angle": angle[held],
            "measured": average.mean[held],
            "predicted": predicted[held],
            "residual": (average.mean - predicted)[held],
            "counts": average.counts[held],
        }


def identify(parameters, simulation, data: MeasuredIAS, settings=None, progress=None):
    """Identify the condition behind a recording (see :class:`Identifier`)."""
    return Identifier(parameters, simulation, data.ppr, settings).identify(data, progress)
