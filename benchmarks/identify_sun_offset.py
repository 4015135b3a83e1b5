"""Can the sun's offset and phase be recovered from a realistic recording? (issue 12)

A recording of ``realistic/sun_eccentricity`` (or ``realistic/sun_fault_eccentricity``) made
as ``planetias record`` makes it (the scenario simulated at 16 samples a line; another path
than the fit's), with IAS noise and edge jitter, is fitted by the periodic mode with the
transmission error's offset ``eccentricity_offset_a, _b`` [um] and the default nuisance
unknowns (plus the fault's loss and tooth when asked), from ``realistic/healthy``'s
parameters. Starts at four phases; the lowest cost wins. Prints the offset and phase found
against the truth, with the Gauss-Newton standard deviations.

    python benchmarks/identify_sun_offset.py --phase-deg 77 --offset-um 20 [--fault 0.3]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time

import numpy as np

from planetias.diagnostics import add_encoder_artefacts
from planetias.estimation import IdentificationSettings, Identifier, MeasuredIAS
from planetias.estimation.data import assess_recording
from planetias.estimation.problem import DEFAULT_NUISANCE, OFFSET_UNKNOWNS, EstimationProblem
from planetias.estimation.solve import fit_residuals
from planetias.estimation.uncertainty import covariance
from planetias.model.dynamics import PlanetaryModel
from planetias.model.encoder_edges import ideal_edge_times
from planetias.scenarios.loader import load_scenario

PPR = 2500


def recording(phase_deg, offset_um, fault, revolutions, noise, jitter, seed):
    name = "realistic/sun_fault_eccentricity" if fault else "realistic/sun_eccentricity"
    overrides = [
        f"simulation.carrier_revolutions={revolutions}",
        f"condition.sun_eccentricity.phase_deg={phase_deg}",
        f"condition.sun_eccentricity.eccentricity_um={offset_um}",
    ]
    if fault:
        overrides.append(f"condition.sun_fault.stiffness_loss={fault}")
    scenario = load_scenario(name, overrides=overrides)
    times = ideal_edge_times(
        PlanetaryModel(scenario.parameters), scenario.simulation, scenario.encoder.ppr
    )
    times = add_encoder_artefacts(
        times, PPR, ias_noise_rad_per_s=noise, timing_jitter_s=jitter, seed=seed
    )
    return MeasuredIAS.from_pulse_times(times, PPR, first_line=2, source=name)


def fit(identifier, data, fault, start_um=10.0):
    quality = assess_recording(
        data, identifier.lines, identifier.orders.sun_fault, identifier.orders.mesh
    )
    scale = max(quality.noise_rms, 1e-12 * quality.mean_speed)
    ref = identifier.reference(data)
    shift, factor, load = identifier.coarse_search(data, ref, None)
    ref["mesh_stiffness_factor"] = factor
    ref["load_torque"] = load if load > 0 else ref["load_torque"]
    if shift:
        data = dataclasses.replace(data, end_line=data.end_line + shift)
    average = data.periodic_average(identifier.lines)
    floor = identifier.numerical_floor(np.array([ref[n] for n in identifier_names()]))["total"]
    unknowns = (*OFFSET_UNKNOWNS, *DEFAULT_NUISANCE)
    if fault:
        ref["stiffness_loss"] = 0.2
        unknowns = ("stiffness_loss", *unknowns)
    best = None
    for phase in np.radians([0.0, 90.0, 180.0, 270.0]):
        start = dict(ref)
        start.update(
            eccentricity_offset_a=start_um * math.cos(phase),
            eccentricity_offset_b=start_um * math.sin(phase),
        )
        problem = EstimationProblem(identifier.model, PPR, unknowns, start)
        res = identifier._residuals(problem, average, scale, None, floor)
        outcome = fit_residuals(res, problem.theta_of(start))
        cost = float(np.sum(res.residuals(outcome.z) ** 2))
        if best is None or cost < best[0]:
            best = (cost, problem, outcome)
    cost, problem, outcome = best
    values = problem.values(np.asarray(outcome.z)[: problem.size])
    cov, _ = covariance(outcome.jacobian, 1.0, problem.scales())
    std = {u: float(math.sqrt(cov[i, i])) for i, u in enumerate(problem.names)}
    return values, std, outcome, shift


def identifier_names():
    from planetias.model.dynamics import PARAMETER_NAMES

    return PARAMETER_NAMES


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--phase-deg", type=float, default=77.0)
    parser.add_argument("--offset-um", type=float, default=20.0)
    parser.add_argument("--fault", type=float, default=0.0)
    parser.add_argument("--revolutions", type=float, default=4.0)
    parser.add_argument("--noise", type=float, default=2e-3, help="IAS noise [rad/s rms]")
    parser.add_argument("--jitter", type=float, default=5e-9, help="edge jitter [s rms]")
    parser.add_argument("--seed", type=int, default=3)
    args = parser.parse_args()
    began = time.perf_counter()
    data = recording(
        args.phase_deg,
        args.offset_um,
        args.fault,
        args.revolutions,
        args.noise,
        args.jitter,
        args.seed,
    )
    healthy = load_scenario("realistic/healthy")
    identifier = Identifier(healthy.parameters, healthy.simulation, PPR, IdentificationSettings())
    values, std, outcome, shift = fit(identifier, data, args.fault)
    a, b = values["eccentricity_offset_a"], values["eccentricity_offset_b"]
    offset, phase = math.hypot(a, b), math.degrees(math.atan2(b, a))
    error = (phase - args.phase_deg + 180.0) % 360.0 - 180.0
    out = {
        "truth": {"offset_um": args.offset_um, "phase_deg": args.phase_deg, "fault": args.fault},
        "found": {"offset_um": offset, "phase_deg": phase, "phase_error_deg": error},
        "std_um": {k: std[k] for k in ("eccentricity_offset_a", "eccentricity_offset_b")},
        "loss": values.get("stiffness_loss"),
        "converged": bool(outcome.converged),
        "iterations": int(outcome.iterations),
        "line_shift": int(shift),
        "seconds": time.perf_counter() - began,
    }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
