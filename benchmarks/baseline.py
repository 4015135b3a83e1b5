"""Baseline benchmark (issue 21): a gearbox 20-70 % off its scenario, tuned from two healthy
recordings, then later recordings judged with and without the baseline.

For each gearbox (``--gearbox``: ``A`` and ``B`` on the paper's set, ``R`` on
``realistic/healthy``, ``P`` as ``R`` with its planets 0.045-0.06 deg off where the scenario
puts them), two healthy 10-revolution recordings at 40 and 75 N m are made the way
``planetias record`` makes them (CVODES at the scenario's tolerances, 16 samples a line, then
0.002 rad/s of white IAS noise and 10 ns of jitter), the baseline is fitted
(:class:`planetias.estimation.BaselineFitter`, default settings) and timed (wall and CPU,
the model build apart), and each value it fitted is compared with the truth. Then a fault
(loss 0.3), a healthy and an eccentricity recording of the same gearbox (``--later``) are
identified against the tuned scenario and against the plain one.

Run: ``python benchmarks/baseline.py [--gearbox A,B,R,P] [--later] [--positions]``
(``--positions``: the planets' position errors among the values fitted). The last line holds
key=value pairs.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from planetias.estimation import (
    BaselineFitter,
    BaselineRecord,
    BaselineSettings,
    IdentificationSettings,
    Identifier,
    MeasuredIAS,
)
from planetias.model.dynamics import PlanetaryModel
from planetias.model.encoder_edges import FIRST_EDGE_LINE, ideal_edge_times
from planetias.model.planet_positions import is_position_error, position_error
from planetias.model.structure import structural_value
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.recordings.recording_io import simulated_recording

GEARBOXES = {
    "A": ("paper", [
        "damping.torsional_ratio=0.03", "damping.mesh_ratio=0.07",
        "model.planet_pin_stiffness_N_per_m=1.4e7", "gearset.masses_kg.sun=2.6",
        "gearset.masses_kg.carrier=6.0",
    ]),
    "B": ("paper", [
        "damping.torsional_ratio=0.013", "damping.mesh_ratio=0.035",
        "model.planet_pin_stiffness_N_per_m=0.75e7", "gearset.masses_kg.planet=0.42",
        "gearset.masses_kg.ring=0.8",
    ]),
    "R": ("realistic", [
        "damping.torsional_ratio=0.03", "damping.mesh_ratio=0.07",
        "model.planet_pin_stiffness_N_per_m=5e8", "gearset.masses_kg.sun=2.6",
        "gearset.masses_kg.carrier=6.0",
    ]),
    # R with planets where the scenario does not put them ([0, 0.03, -0.02] deg there)
    "P": ("realistic", [
        "damping.torsional_ratio=0.03", "damping.mesh_ratio=0.07",
        "model.planet_pin_stiffness_N_per_m=5e8", "gearset.masses_kg.sun=2.6",
        "gearset.masses_kg.carrier=6.0", "gearset.planet_position_error_deg=[0, -0.015, 0.04]",
    ]),
}  # fmt: skip
LOADS = (40.0, 75.0)
POSITIONS = [False]  # --positions: the planets' position errors fitted too
PPR = 2500


def recording(name: str, overrides, seed: int) -> MeasuredIAS:
    scenario = load_scenario(
        name, [*overrides, "simulation.carrier_revolutions=10", "encoder.line_error_urad_rms=0"]
    )
    times = ideal_edge_times(PlanetaryModel(scenario.parameters), scenario.simulation, PPR)
    rec = simulated_recording(
        times, PPR, timing_jitter_s=10e-9, ias_noise_rad_per_s=0.002, seed=seed
    )
    return MeasuredIAS.from_pulse_times(
        rec.pulse_times, PPR, first_line=FIRST_EDGE_LINE, source=f"{name}/{seed}"
    )


def true_value(params, name: str) -> float:
    if name == "mesh_damping_ratio":
        return params.damping.mesh
    if name == "mesh_stiffness_factor":
        return params.stiffness.factor
    if is_position_error(name):
        return position_error(params, name)
    return structural_value(name).get(params)


def run(key: str, later: bool) -> dict:
    family, gearbox = GEARBOXES[key]
    healthy = f"{family}/healthy"
    truth = load_scenario(healthy, gearbox).parameters
    records = [
        BaselineRecord(recording(healthy, [*gearbox, f"operating.load_torque_Nm={load}"],
                                 int(load)), load)
        for load in LOADS
    ]  # fmt: skip
    scenario = load_scenario(healthy)
    began = time.perf_counter()
    settings = BaselineSettings(positions=POSITIONS[0])
    fitter = BaselineFitter(scenario.parameters, scenario.simulation, PPR, settings)
    build = time.perf_counter() - began
    wall, cpu = time.perf_counter(), time.process_time()
    result = fitter.fit(records)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    print(f"\n== gearbox {key} ({healthy}): {'; '.join(gearbox)}")
    print(f"build {build:.1f} s; fit {wall:.1f} s wall, {cpu:.1f} s CPU, {result.iterations} "
          f"Jacobians, {fitter.evaluations} evaluations, converged {result.converged} "
          f"({result.message})")  # fmt: skip
    info = result.information
    print(f"information matrix: rank {info['rank']} of {info['candidates']}, "
          f"condition {info['condition']:.3g}")  # fmt: skip
    print("| value | kind | scenario | estimate | std | truth | z | in 95 % |")
    print("|---|---|---|---|---|---|---|---|")
    zs, covered = [], 0
    for v in result.tuned:
        t = true_value(truth, v.name)
        if v.additive:  # a planet's position error [rad]: its deviation from the truth in
            # the order of the fit or of a branch it could not exclude (told as a set)
            planet = int(v.name.split("_")[1])
            orders = [v.estimate, *(math.radians(b["errors_deg"][planet])
                                    for b in result.position_branches)]  # fmt: skip
            z = min(((e - t) / v.relative_std for e in orders), key=abs)
        else:
            z = math.log(v.estimate / t) / v.relative_std
        inside = abs(z) <= 1.96 if v.additive else v.interval95[0] <= t <= v.interval95[1]
        covered += inside
        zs.append(abs(z))
        if v.additive:  # shown in degrees
            print(f"| {v.name} [deg] | {v.kind} | {math.degrees(v.scenario):.4g} | "
                  f"{math.degrees(v.estimate):.4g} | {math.degrees(v.relative_std):.2g} | "
                  f"{math.degrees(t):.4g} | {z:+.2f} | {inside} |")  # fmt: skip
            continue
        print(f"| {v.name} | {v.kind} | {v.scenario:.4g} | {v.estimate:.4g} | "
              f"{100 * v.relative_std:.2g} % | {t:.4g} | {z:+.2f} | {inside} |")  # fmt: skip
    for u in result.untold:
        print(f"| {u.name} | not fitted | {u.value:.4g} | | | {true_value(truth, u.name):.4g}"
              f" | | {u.reason[:70]} |")  # fmt: skip
    print("residual over noise:", [round(r.residual_over_noise, 3) for r in result.records])
    out = {"wall": wall, "cpu": cpu, "covered": covered, "fitted": len(result.tuned),
           "max_z": max(zs) if zs else math.nan}  # fmt: skip
    if later:
        out.update(judge(key, family, gearbox, scenario, result))
    return out


def judge(key, family, gearbox, scenario, result) -> dict:
    uncertainty = result.uncertainty()
    settings = IdentificationSettings()
    against = Identifier(result.parameters, scenario.simulation, PPR, settings, uncertainty)
    plain = Identifier(scenario.parameters, scenario.simulation, PPR, settings)
    right = wrong = 0
    for condition, expected in (("sun_fault", "localized fault"), ("healthy", "healthy"),
                                ("sun_eccentricity", "eccentricity")):  # fmt: skip
        data = recording(f"{family}/{condition}", gearbox, 7)
        for label, ident in (("tuned", against), ("plain", plain)):
            r = ident.identify(data)
            loss = r.estimates["tooth_stiffness_loss"]
            size = next(v for k, v in r.estimates.items() if k.startswith("eccentricity")
                        and not k.endswith("phase_deg"))  # fmt: skip
            phase = r.estimates.get("eccentricity_phase_deg")
            shown = ""
            if phase is not None and phase.value is not None:
                shown = f", phase {phase.value:.1f} deg"
            ok = r.verdict == expected
            if label == "tuned":
                right += ok
            elif r.verdict not in ("inconclusive", expected):
                wrong += 1
            print(f"{key} {condition} against {label}: {r.verdict} (residual "
                  f"{r.adequacy.residual_over_noise:.3g} x noise), loss {loss.value:.4f} "
                  f"[{loss.ci95[0]:.4f}, {loss.ci95[1]:.4f}], {size.name} {size.value:.4g}"
                  f"{shown}, {r.seconds:.1f} s")  # fmt: skip
    return {"later_right": right, "plain_wrong": wrong}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--gearbox", default="A,B")
    parser.add_argument("--later", action="store_true")
    parser.add_argument("--positions", action="store_true")
    args = parser.parse_args()
    POSITIONS[0] = args.positions
    results = {k: run(k, args.later) for k in args.gearbox.split(",")}
    pairs = " ".join(f"{k}_{n}={v:.4g}" for k, r in results.items() for n, v in r.items())
    print(pairs)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
