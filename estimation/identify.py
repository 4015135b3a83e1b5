"""From a recording to the gearbox's condition: fits, model selection, estimates.

The sequence (periodic mode; the multiple-shooting mode refines each fit afterwards):

1. the recording's quality (:func:`.data.assess_recording`): too short or too noisy stops
   here, with the figures behind it;
2. *healthy*: the nuisance unknowns alone (speed from the mean IAS, load and damping from the
   scenario's operating point as the start, encoder offset 0);
3. *localized fault*: every tooth up to Z_s/N scored against the healthy residual
   (:func:`.multistart.fault_scores`); the best is fitted with the loss free, the next
   (when its score is at least a quarter of the best's) screened from the best's optimum;
4. *eccentricity*: (a, b) seeded by :func:`.multistart.eccentricity_seeds` (Eq. 14's depth)
   or :func:`.multistart.offset_seeds` (the sun offset's transmission error [um]), as
   :mod:`.eccentricity_mechanism` decides for the gear set;
5. *both*: the fault's tooth and loss with the eccentricity fit's phase, fitted, then the
   eccentricity turned by 360/N and 720/N degrees from that optimum and screened (the turns
   are equivalent alone, not beside a fault: :func:`.multistart.multistart`);
6. the verdict by BIC (:mod:`.selection`), the estimates of the selected model with their
   uncertainty (:mod:`.uncertainty`), and bounds for what it does not contain.

The scenario gives the gear set and the operating point; its condition is ignored (the model
is built healthy, the fault and eccentricity being its symbolic parameters), so every fit
starts from the wrong place and the recording decides.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time

import numpy as np

from planetias.model.dynamics import PARAMETER_INDEX, PARAMETER_NAMES, PlanetaryModel
from planetias.model.orders import characteristic_orders
from planetias.model.parameters import Condition

from .candidate import candidate_fit
from .conclusion import adequacy, refine_nested, resolved
from .data import MeasuredIAS, RecordingError, assess_recording
from .eccentricity_mechanism import carrier_is_symmetric, default_mechanism, mechanism
from .integration import LineIntegrators
from .multistart import Start, eccentricity_seeds, fault_scores, multistart, offset_seeds
from .observation import EncoderObservation
from .periodic_fit import PeriodicModel, PeriodicResiduals, lines_per_period
from .preparation import (
    FACTOR_GRID,
    FACTOR_RANGE,
    check_gear_set,
    coarse_search,
    numerical_floor,
)
from .problem import EstimationProblem
from .reporting import condition_estimates, symmetry_of
from .result import CandidateFit, ConvergenceError, Identification
from .selection import compare
from .settings import ADEQUACY_THRESHOLD, INCONCLUSIVE, MODES, IdentificationSettings

__all__ = [
    "ADEQUACY_THRESHOLD",
    "INCONCLUSIVE",
    "MODES",
    "IdentificationSettings",
    "Identifier",
    "candidate_fit",
    "identify",
]

log = logging.getLogger(__name__)


def _with_jacobian(res, outcome):
    """The outcome with its Jacobian at the optimum (computed when the solver kept none)."""
    if outcome.jacobian is not None:
        return outcome
    res.residuals(outcome.z)
    return dataclasses.replace(outcome, jacobian=res.jacobian(outcome.z))


class Identifier:
    """The identification machinery of one gear set and operating point, built once.

    Parameters
    ----------
    parameters : PlanetaryModelParameters
        The gear set, shafts, damping, operating point; the condition is ignored.
    simulation : SimulationSettings
        Integrator and tolerances.
    ppr : int
        Encoder lines per revolution [-].
    settings : IdentificationSettings, optional
    """

    def __init__(self, parameters, simulation, ppr: int, settings=None):
        self.settings = settings or IdentificationSettings()
        healthy = dataclasses.replace(parameters, condition=Condition())
        self.model = PlanetaryModel(healthy)
        self.ppr = int(ppr)
        self.lines = lines_per_period(self.model, self.ppr)
        self.observation = EncoderObservation(self.model, self.ppr)
        self.integrators = LineIntegrators(
            self.model, simulation, self.ppr, self.settings.jit, self.settings.threads
        )
        self.periodic = PeriodicModel(self.integrators, self.observation, self.lines)
        g = parameters.gearset
        self.orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
        self.symmetry = symmetry_of(g)
        self.mechanism = mechanism(
            self.settings.eccentricity_model or default_mechanism(parameters)
        )
        self.carrier_symmetric = carrier_is_symmetric(parameters)
        self.operating = parameters.operating
        self.damping = parameters.damping

    # -- pieces ----------------------------------------------------------------------------
    def reference(self, data: MeasuredIAS) -> dict:
        """The starting values: healthy, speed from the mean IAS, the scenario's load."""
        ref = dict(zip(PARAMETER_NAMES, self.model.nominal_parameters, strict=True))
        ref.update(stiffness_loss=0.0, fault_tooth=0.0, **self.mechanism.zero())
        ref["input_speed"] = float(data.speed.mean()) * self.model.ratio
        ref.update(encoder_offset=0.0, ias_offset=0.0)
        return ref

    def coarse_search(self, data: MeasuredIAS, reference: dict, factors=None):
        """:func:`.preparation.coarse_search` of this identifier."""
        return coarse_search(self, data, reference, factors)

    def check_gear_set(self, data: MeasuredIAS):
        """:func:`.preparation.check_gear_set` of this identifier."""
        return check_gear_set(self, data)

    def _residuals(self, problem, average, scale, warm, floor) -> PeriodicResiduals:
        res = PeriodicResiduals(problem, self.periodic, average, scale, floor)
        res.adopt_warm_start(warm)
        return res

    def numerical_floor(self, p: np.ndarray, encoder_offset: float = 0.0) -> dict:
        """:func:`.preparation.numerical_floor` of this identifier."""
        return numerical_floor(self, p, encoder_offset)

    def identify(self, data: MeasuredIAS, progress=None) -> Identification:
        """Identify the condition behind a recording.

        Parameters
        ----------
        data : MeasuredIAS
            The recording's IAS (its ``ppr`` must be this identifier's).
        progress : callable, optional
            ``progress(stage, iteration, cost)`` after every Gauss-Newton iteration.

        Raises
        ------
        RecordingError
            Too short or too noisy (``error.quality`` has the figures).
        ConvergenceError
            A fit that matters did not converge (``error.fit`` has its last iterate).
        """
        began = time.perf_counter()
        if data.ppr != self.ppr:
            raise ValueError(f"the recording has ppr={data.ppr}, the identifier {self.ppr}")
        s = self.settings
        raw = data
        drift = math.nan
        if s.remove_drift and s.mode == "periodic":
            data, drift = data.without_drift(self.lines)
        self.check_gear_set(data)
        quality = assess_recording(data, self.lines, self.orders.sun_fault, self.orders.mesh)
        if not quality.identifiable:
            raise RecordingError(f"{data.source}: {quality.reason}", quality)
        scale = max(quality.noise_rms, 1e-12 * quality.mean_speed)
        nuisance = tuple(s.nuisance)
        ref = self.reference(data)
        factors = None
        if "mesh_stiffness_factor" in nuisance:
            factors = np.geomspace(1.0 / FACTOR_RANGE, FACTOR_RANGE, FACTOR_GRID)
        shift, factor, load = self.coarse_search(data, ref, factors)
        log.info(
            "coarse search: line shift %d, mesh stiffness factor %.4g, load %.4g N m",
            shift,
            factor,
            load,
        )
        if "encoder_offset" not in nuisance:
            shift = 0
        ref["mesh_stiffness_factor"] = factor
        if "load_torque" in nuisance and load > 0:
            ref["load_torque"] = load
        notes_search = {"line_shift": shift, "mesh_stiffness_factor": factor, "load": load}
        if shift:
            data = dataclasses.replace(data, end_line=data.end_line + shift)
            raw = dataclasses.replace(raw, end_line=raw.end_line + shift)
        average = data.periodic_average(self.lines)
        floor = self.numerical_floor(np.array([ref[n] for n in PARAMETER_NAMES]))
        log.info("numerical floor of the prediction: %.3g rad/s rms", floor["total"])
        fits: dict[str, CandidateFit] = {}
        notes: dict = {
            "model_floor": floor,
            "speed_drift_percent": drift,
            "coarse_search": notes_search,
        }

        def report(stage):
            if progress is None:
                return None
            return lambda i, cost, z: progress(stage, i, cost)

        def run(name, starts, tooth_of, relay=None):
            t0 = time.perf_counter()
            best, outcome, res, tried, total = multistart(
                starts, s.solver, s.screening_iterations, report(name), relay
            )
            fit = candidate_fit(name, res, outcome, tooth_of(best), tried, time.perf_counter() - t0)
            fit = dataclasses.replace(fit, iterations=total)
            fits[name] = fit
            log.info(
                "%s fit: %s after %d iterations, chi2 %.6g, %.1f s",
                name,
                "converged" if fit.converged else "not converged",
                total,
                fit.chi_square,
                fit.seconds,
            )
            return res, outcome, fit

        def start(label, unknowns, reference, values, warm):
            problem = EstimationProblem(self.model, self.ppr, unknowns, reference)
            res = self._residuals(problem, average, scale, warm, floor["total"])
            return Start(label, res, problem.theta_of(dict(reference, **values)))

        # healthy; a fit that stalls (the healthy model on a faulty gearbox cannot explain it)
        # is a result of that candidate, and the others start from where it stopped
        res_h, out_h, fit_h = run(
            "healthy",
            [start("the scenario's operating point", nuisance, ref, {}, None)],
            lambda i: None,
        )
        healthy = fit_h.values
        warm = res_h.warm_start
        out_h = _with_jacobian(res_h, out_h)

        # localized fault: the teeth whose fault would explain at least a quarter of what
        # the best one does
        teeth = range(self.symmetry.tooth_shift or self.model.params.gearset.sun_teeth)
        scores = fault_scores(res_h, out_h.z, out_h.jacobian, teeth)
        notes["tooth_scores"] = {sc.tooth: sc.chi2_decrease for sc in scores}
        notes["loss_signatures"] = {sc.tooth: sc.signature for sc in scores}
        notes["healthy_jacobian"] = out_h.jacobian
        top = scores[0].chi2_decrease
        chosen = [sc for sc in scores if sc.loss > 0 and sc.chi2_decrease >= 0.25 * top]
        chosen = chosen[: s.fault_candidates] or scores[:1]
        starts = [
            start(
                f"tooth {sc.tooth}",
                ("stiffness_loss", *nuisance),
                dict(healthy, fault_tooth=float(sc.tooth)),
                {"stiffness_loss": min(max(sc.loss, 0.02), 0.9)},
                warm,
            )
            for sc in chosen
        ]

        def relay_tooth(start_k, values):
            """Another tooth with the first tooth's fitted loss and nuisance."""
            tooth_k = float(start_k.residuals.problem.reference["fault_tooth"])
            ref_k = dict(values, fault_tooth=tooth_k)
            problem = EstimationProblem(
                self.model, self.ppr, start_k.residuals.problem.names, ref_k
            )
            res = self._residuals(
                problem, average, scale, start_k.residuals.warm_start, floor["total"]
            )
            return Start(start_k.label, res, problem.theta_of(ref_k), start_k.meta)

        _, _, fit_f = run("localized fault", starts, lambda i: chosen[i].tooth, relay_tooth)

        # eccentricity
        mech = self.mechanism
        ab = mech.unknowns
        seeding = offset_seeds if mech.first_order else eccentricity_seeds
        seeds = seeding(res_h, out_h.z, out_h.jacobian, s.eccentricity_starts)
        notes["depth_square_signature"] = seeds.square_signature
        notes["offset_signatures"] = seeds.linear_signatures
        starts = [
            start(
                mech.label(size, phase),
                (*ab, *nuisance),
                healthy,
                mech.values_of(size, phase),
                warm,
            )
            for size, phase in seeds.starts
        ]
        res_e, out_e, fit_e = run("eccentricity", starts, lambda i: None)

        # both: the fault's tooth scored again beside the fitted eccentricity (against the
        # healthy residual an eccentricity's signature can outweigh the fault's and pick
        # another tooth: tooth 1 for tooth 0 beside a 20 um offset, measured), then the
        # eccentricity turned by 0, 360/N, 720/N degrees
        tooth, base = fit_f.fault_tooth, fit_f.values
        if fit_e.converged:
            out_e = _with_jacobian(res_e, out_e)
            beside = fault_scores(res_e, out_e.z, out_e.jacobian, teeth)
            notes["tooth_scores_beside_eccentricity"] = {
                sc.tooth: sc.chi2_decrease for sc in beside
            }
            if beside[0].loss > 0 and beside[0].tooth != tooth:
                tooth = beside[0].tooth
                loss = min(max(beside[0].loss, 0.02), 0.9)
                base = dict(fit_e.values, fault_tooth=float(tooth), stiffness_loss=loss)
                log.info(
                    "both: tooth %d beside the eccentricity (alone: %d)", tooth, fit_f.fault_tooth
                )
        size, phase = mech.size_and_phase(fit_e.values)
        size = min(max(size, mech.small), mech.largest)
        turns = self.symmetry.planets if self.symmetry.tooth_shift else 1
        condition = ("stiffness_loss", *ab)
        starts = []
        for j in range(turns):
            ph = phase + 2.0 * math.pi * j / turns
            st = start(
                f"tooth {tooth}, phase {math.degrees(ph):.0f} deg",
                (*condition, *nuisance),
                base,
                mech.values_of(size, ph),
                warm,
            )
            starts.append(dataclasses.replace(st, meta={"turn_deg": 360.0 * j / turns}))

        def relay(start_j, values):
            """The start's turn of the eccentricity applied to the first start's optimum."""
            turn = math.radians(start_j.meta.get("turn_deg", 0.0))
            size_0, phase_0 = mech.size_and_phase(values)
            turned = mech.values_of(size_0, phase_0 + turn)
            problem = EstimationProblem(
                self.model, self.ppr, start_j.residuals.problem.names, values
            )
            res = self._residuals(
                problem, average, scale, start_j.residuals.warm_start, floor["total"]
            )
            return Start(start_j.label, res, problem.theta_of(dict(values, **turned)), start_j.meta)

        run("both", starts, lambda i: tooth, relay)
        nested = min((fit_f, fit_e), key=lambda f: f.chi_square)
        if fits["both"].chi_square > nested.chi_square:
            # "both" holds either nested model: started from an eccentricity that the record
            # does not have (a lone fault), it can stall above the fault fit (chi-square per
            # degree of freedom 77 against 1.0 on a noise-free record, measured); restart it
            # from the better nested optimum with the other effect small
            first = fits["both"]
            values = dict(nested.values)
            if nested is fit_f:
                values.update(mech.values_of(mech.small, phase))
            else:
                values.update(stiffness_loss=0.02, fault_tooth=float(tooth))
            again = [
                start(f"from the {nested.candidate} fit", (*condition, *nuisance), values, {}, warm)
            ]
            run("both", again, lambda i: tooth)
            if fits["both"].chi_square > first.chi_square:
                fits["both"] = first
            else:
                fits["both"] = dataclasses.replace(
                    fits["both"],
                    iterations=fits["both"].iterations + first.iterations,
                    seconds=fits["both"].seconds + first.seconds,
                    starts=first.starts + fits["both"].starts,
                )

        refine_nested(fits, start, run, warm)

        if s.mode == "multiple_shooting":
            from .multiple_shooting import refine_fits

            combined = math.hypot(scale, floor["total"])
            fits, notes["curves"] = refine_fits(self, raw, fits, combined, progress)

        notes["line_shift"] = shift
        return self._conclude(data, fits, quality, notes, began, average)

    def _conclude(self, data, fits, quality, notes, start, average) -> Identification:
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
        # a candidate is not preferred for an effect it cannot tell from zero: the nested one
        # without that effect holds the same information (Occam, beyond what BIC counts when
        # the residuals sit at a noise-free record's numerical floor)
        drop = {"both": (("stiffness_loss", "eccentricity"), ("eccentricity", "localized fault"))}
        drop["localized fault"] = (("stiffness_loss", "healthy"),)
        drop["eccentricity"] = (("eccentricity", "healthy"),)
        changed = True
        while changed:
            changed = False
            for effect, nested in drop.get(verdict, ()):
                if fits[nested].converged and not resolved(fits[verdict], effect):
                    verdict, changed = nested, True
                    break
        selected = fits[verdict]
        # a fit that stopped short of converging where its criterion, at what its last
        # linearisation promised, beats the selected one's might have won: then the
        # selection cannot be trusted
        values = {e.candidate: getattr(e, criterion) for e in evidence}
        penalty = {e.candidate: values[e.candidate] + 2.0 * e.log_likelihood for e in evidence}
        failed = []
        for f in fits.values():
            if f.converged or f.candidate == verdict:
                continue
            promised = f.promised_chi_square
            reach = f.chi_square if not math.isfinite(promised) else min(promised, f.chi_square)
            if penalty[f.candidate] + reach < values[verdict]:
                failed.append(f)
        if not selected.converged or failed:
            worst = failed[0] if failed else selected
            raise ConvergenceError(
                f"the {worst.candidate} fit did not converge ({worst.message}); the model "
                "selection cannot be trusted",
                worst,
                fits,
            )
        floor = notes["model_floor"]["total"]
        adequacy_ = adequacy(selected, quality, floor, self.settings.adequacy_threshold)
        estimates = condition_estimates(self, verdict, fits, notes)
        curves = notes["curves"][verdict] if "curves" in notes else None
        curves = curves or self._curves(fits[verdict], average)
        return Identification(
            verdict=verdict if adequacy_.adequate else INCONCLUSIVE,
            criterion=criterion,
            estimates=estimates,
            selected=selected,
            fits=fits,
            evidence=evidence,
            quality=quality,
            symmetry=self.symmetry,
            mode=self.settings.mode,
            iterations=sum(f.iterations for f in fits.values()),
            seconds=time.perf_counter() - start,
            residual_rms=selected.residual_rms,
            fit_curves=curves,
            tooth_scores=notes.get("tooth_scores", {}),
            line_shift=notes.get("line_shift", 0),
            adequacy=adequacy_,
            best_candidate=verdict,
            speed_drift_percent=notes.get("speed_drift_percent", math.nan),
            eccentricity_model=self.mechanism.name,
        )

    def _curves(self, fit: CandidateFit, average) -> dict:
        p = np.array([fit.values[n] for n in PARAMETER_NAMES])
        if fit.fault_tooth is not None:
            p[PARAMETER_INDEX["fault_tooth"]] = fit.fault_tooth
        predicted, _ = self.periodic.predict(p, fit.values["encoder_offset"])
        predicted = predicted + fit.values["ias_offset"]
        angle = 2.0 * math.pi * np.arange(self.lines) / self.ppr
        return {
            "angle": angle,
            "measured": average.mean,
            "predicted": predicted,
            "residual": average.mean - predicted,
            "counts": average.counts,
        }


def identify(parameters, simulation, data: MeasuredIAS, settings=None, progress=None):
    """Identify the condition behind a recording (see :class:`Identifier`)."""
    return Identifier(parameters, simulation, data.ppr, settings).identify(data, progress)
