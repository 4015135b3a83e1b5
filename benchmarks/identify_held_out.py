"""Identification on held-out recordings: values, noise and scenarios nobody tuned to (issue 9).

Every recording is made the way ``planetias record`` makes it
(:func:`planetias.model.encoder_edges.ideal_edge_times`: the scenario simulated
at 16 samples a line, crossings on a Hermite interpolant), not by the fit's own encoder
model, and identified with ``paper/healthy``'s parameters (periodic mode, default settings).

Cases (``--cases``, comma-separated):

* ``random``: each seed draws a condition (healthy, fault, eccentricity, both), a tooth
  stiffness loss in [0.05, 0.5], an eccentricity depth in [0.3, 0.6] at any phase, IAS noise
  in [0, 0.005] rad/s and edge jitter in [0, 10] ns (every third seed noise free); the
  faulty tooth is tooth 0 to 6 at random. Targets: verdict 100 %, loss within
  0.02, phase within 5 deg modulo 120, 95 % intervals covering the truth in 90 % of runs.
* ``mismatch``: the gearbox differs from the scenario fitted: face width 15 % off (23 mm),
  every mass 10 % heavier or lighter. Target: the right verdict or ``inconclusive``, never a
  wrong condition.
* ``other-gear-set``: a recording of a set with 81 ring and 30 planet teeth. Target: refused
  (RecordingMismatchError, exit 2 in the CLI) or ``inconclusive``.

Run: ``python benchmarks/identify_held_out.py [--seeds 8] [--cases random,mismatch,
other-gear-set] [--revolutions 10]``. The last line holds key=value pairs.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

import numpy as np

from planetias.diagnostics import add_encoder_artefacts
from planetias.estimation import INCONCLUSIVE, Identifier, MeasuredIAS, RecordingMismatchError
from planetias.model.dynamics import PlanetaryModel
from planetias.model.encoder_edges import ideal_edge_times
from planetias.scenarios.loader import load_scenario

PPR = 2500
LABELS = {
    "healthy": "healthy",
    "sun_fault": "localized fault",
    "sun_eccentricity": "eccentricity",
    "sun_fault_eccentricity": "both",
}
MASSES = {"sun": 2.12, "planet": 0.32, "ring": 0.58, "carrier": 4.79}


def wrap(error: float, period: float) -> float:
    return (error + period / 2.0) % period - period / 2.0


def make(name, overrides, revolutions, noise, jitter, seed):
    scenario = load_scenario(
        f"paper/{name}", overrides=[f"simulation.carrier_revolutions={revolutions}", *overrides]
    )
    times = ideal_edge_times(PlanetaryModel(scenario.parameters), scenario.simulation, PPR)
    if noise or jitter:
        times = add_encoder_artefacts(
            times, PPR, ias_noise_rad_per_s=noise, timing_jitter_s=jitter, seed=seed
        )
    return MeasuredIAS.from_pulse_times(times, PPR, first_line=2, source=f"{name}/{seed}")


def identify(identifier, data):
    start = time.perf_counter()
    try:
        result = identifier.identify(data)
    except RecordingMismatchError as error:
        return None, time.perf_counter() - start, str(error)
    return result, time.perf_counter() - start, ""


def random_case(identifier, seed, revolutions):
    rng = np.random.default_rng(5000 + seed)
    name = list(LABELS)[seed % 4]
    loss = float(rng.uniform(0.05, 0.5))
    depth = float(rng.uniform(0.3, 0.6))
    phase = float(rng.uniform(0.0, 360.0))
    tooth = int(rng.integers(0, 7))
    noise = 0.0 if seed % 3 == 0 else float(rng.uniform(0.0, 0.005))
    jitter = 0.0 if noise == 0.0 else float(rng.uniform(0.0, 10e-9))
    overrides = []
    if "fault" in name:
        overrides += [
            f"condition.sun_fault.stiffness_loss={loss}",
            f"condition.sun_fault.tooth={tooth}",
        ]
    if "eccentricity" in name:
        overrides += [
            f"condition.sun_eccentricity.depth={depth}",
            f"condition.sun_eccentricity.phase_deg={phase}",
        ]
    data = make(name, overrides, revolutions, noise, jitter, seed)
    result, seconds, _ = identify(identifier, data)
    row = {
        "case": f"{name} loss {loss:.3f} depth {depth:.3f} phase {phase:.1f} noise {noise:.4f} "
        f"jitter {jitter * 1e9:.1f} ns",
        "expected": LABELS[name],
        "seconds": seconds,
        "verdict": "refused" if result is None else result.verdict,
        "covered": [],
    }
    if result is None:
        return row
    est = result.estimates
    true_loss = loss if "fault" in name else 0.0
    true_depth = depth if "eccentricity" in name else 0.0
    row["loss_error"] = est["tooth_stiffness_loss"].value - true_loss
    row["depth_error"] = est["eccentricity_depth"].value - true_depth
    for key, true in (("tooth_stiffness_loss", true_loss), ("eccentricity_depth", true_depth)):
        low, high = est[key].ci95
        row["covered"].append((key, low <= true <= high))
    p = est["eccentricity_phase_deg"]
    if p.value is not None and "eccentricity" in name:
        err = wrap(p.value - phase, result.symmetry.phase_period_deg)
        row["phase_error"] = err
        row["covered"].append(
            ("eccentricity_phase_deg", p.ci95[0] - p.value <= err <= p.ci95[1] - p.value)
        )
    row["adequacy"] = result.adequacy.residual_over_noise
    return row


def mismatch_cases():
    heavy = [f"gearset.masses_kg.{k}={1.1 * v:.4f}" for k, v in MASSES.items()]
    light = [f"gearset.masses_kg.{k}={0.9 * v:.4f}" for k, v in MASSES.items()]
    for name in ("sun_fault", "healthy", "sun_eccentricity"):
        yield name, "face width 23 mm", ["gearset.face_width_mm=23"]
    for name in ("sun_fault", "healthy"):
        yield name, "masses +10 %", heavy
        yield name, "masses -10 %", light


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=8, help="random recordings")
    parser.add_argument("--cases", default="random,mismatch,other-gear-set")
    parser.add_argument("--revolutions", type=float, default=10.0)
    args = parser.parse_args()
    cases = {c.strip() for c in args.cases.split(",") if c.strip()}
    base = load_scenario("paper/healthy")
    start = time.perf_counter()
    identifier = Identifier(base.parameters, base.simulation, PPR)
    print(f"identifier built in {time.perf_counter() - start:.1f} s", flush=True)
    rows, wrong = [], 0
    if "random" in cases:
        for seed in range(args.seeds):
            row = random_case(identifier, seed, args.revolutions)
            rows.append(row)
            print(
                f"{row['case']}: {row['verdict']} (expected {row['expected']}) "
                f"loss err {row.get('loss_error', math.nan):+.4f} phase err "
                f"{row.get('phase_error', math.nan):+.2f} deg adequacy "
                f"{row.get('adequacy', math.nan):.3g} {row['seconds']:.1f} s",
                flush=True,
            )
    mismatched = []
    if "mismatch" in cases:
        for name, what, overrides in mismatch_cases():
            data = make(name, overrides, args.revolutions, 0.002, 10e-9, 7)
            result, seconds, refused = identify(identifier, data)
            verdict = "refused" if result is None else result.verdict
            ok = verdict in (LABELS[name], INCONCLUSIVE, "refused")
            wrong += not ok
            mismatched.append((name, what, verdict, seconds))
            extra = "" if result is None else f" adequacy {result.adequacy.residual_over_noise:.3g}"
            print(f"mismatch {name} ({what}): {verdict}{extra} {seconds:.1f} s", flush=True)
    if "other-gear-set" in cases:
        for noise in (0.0, 0.003):
            data = make(
                "sun_fault",
                ["gearset.teeth.planet=30", "gearset.teeth.ring=81"],
                args.revolutions,
                noise,
                5e-9 if noise else 0.0,
                3,
            )
            result, seconds, refused = identify(identifier, data)
            verdict = "refused" if result is None else result.verdict
            wrong += verdict not in (INCONCLUSIVE, "refused")
            print(f"other gear set (noise {noise}): {verdict} {refused[:90]} {seconds:.1f} s")
    right = sum(r["verdict"] == r["expected"] for r in rows)
    loss = [abs(r["loss_error"]) for r in rows if "loss_error" in r and "fault" in r["case"]]
    phase = [abs(r["phase_error"]) for r in rows if "phase_error" in r]
    cov = [ok for r in rows for _, ok in r["covered"]]
    cov_phase = [ok for r in rows for k, ok in r["covered"] if k == "eccentricity_phase_deg"]
    seconds = [r["seconds"] for r in rows]
    print(
        f"random_runs={len(rows)} verdicts_right={right} "
        f"loss_abs_error_max={max(loss, default=math.nan):.3g} "
        f"phase_abs_error_max_deg={max(phase, default=math.nan):.3g} "
        f"coverage_all={sum(cov) / max(len(cov), 1):.3f} "
        f"coverage_phase={sum(cov_phase) / max(len(cov_phase), 1):.3f} "
        f"seconds_median={statistics.median(seconds) if seconds else math.nan:.1f} "
        f"mismatch_runs={len(mismatched)} wrong_conditions={wrong}"
    )
    return 0 if right == len(rows) and wrong == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
