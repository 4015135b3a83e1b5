"""Which gear: held-out recordings of sun, ring and planet tooth faults, with and without an
eccentricity, identified through the public API.

Each case is drawn per seed (values nobody tuned to): a loss of 0.1-0.4 on any tooth of its
gear, for half of the cases of each gear an Eq. 14 eccentricity of depth 0.35-0.6 at any
phase; 10 carrier revolutions at 2500 PPR made by ``planetias.record`` (CVODES, the encoder's
crossings, 0.002 rad/s of white IAS noise and 10 ns of timing jitter), identified against
``paper/healthy`` by ``planetias.identify`` (the fit's candidates, the location chains). The
same identifier serves every case (built once per process, its time reported apart).

Reported per case: the verdict and the gear against the truth, the loss's error and whether
its 95 % interval holds the truth, the wall time of the identification; then the counts.

Run: ``python benchmarks/identify_fault_gears.py [--seeds 2] [--first-seed 1]``. The last
line holds key=value pairs.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import planetias

ENCODER = {
    "simulation.carrier_revolutions": 10,
    "encoder.ias_noise_rad_per_s": 0.002,
    "encoder.timing_jitter_ns": 10,
}
TEETH = {"sun": 21, "ring": 84, "planet": 31}
SCENARIOS = {"sun": "paper/sun_fault", "ring": "paper/ring_fault", "planet": "paper/planet_fault"}


def case(gear: str, with_eccentricity: bool, seed: int) -> tuple[dict, dict]:
    """The overrides of one drawn case and its truth."""
    rng = np.random.default_rng(9000 + 7 * seed + len(gear) + 3 * with_eccentricity)
    loss = float(rng.uniform(0.1, 0.4))
    tooth = int(rng.integers(0, TEETH[gear]))
    over = dict(ENCODER)
    over[f"condition.{gear}_fault.stiffness_loss"] = loss
    over[f"condition.{gear}_fault.tooth"] = tooth
    truth = {"gear": gear, "loss": loss, "tooth": tooth, "verdict": "localized fault"}
    if gear == "planet":
        over["condition.planet_fault.planet"] = int(rng.integers(0, 3))
    if with_eccentricity:
        depth, phase = float(rng.uniform(0.35, 0.6)), float(rng.uniform(0.0, 360.0))
        over.update(
            {
                "condition.sun_eccentricity.model": "modulation",
                "condition.sun_eccentricity.depth": depth,
                "condition.sun_eccentricity.phase_deg": phase,
            }
        )
        truth.update(depth=depth, phase=phase, verdict="both")
    return over, truth


def run(gear, with_eccentricity, seed) -> dict:
    over, truth = case(gear, with_eccentricity, seed)
    recording = planetias.record(planetias.load_scenario(SCENARIOS[gear], over), seed=seed)
    began = time.perf_counter()
    doc = planetias.identify(recording, "paper/healthy").to_dict()
    seconds = time.perf_counter() - began
    loss = doc["tooth_stiffness_loss"]
    row = {
        "case": f"{gear} loss {truth['loss']:.3f} tooth {truth['tooth']}"
        + (f" depth {truth['depth']:.3f} phase {truth['phase']:.1f}" if with_eccentricity else ""),
        "expected": (truth["verdict"], gear),
        "got": (doc["verdict"], doc["fault_location"]),
        "seconds": seconds,
        "loss_error": None,
        "covered": None,
    }
    if loss["value"] is not None and doc["fault_location"] == gear:
        row["loss_error"] = loss["value"] - truth["loss"]
        low, high = loss["ci95"]
        row["covered"] = bool(low <= truth["loss"] <= high)
    return row


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--first-seed", type=int, default=1)
    args = parser.parse_args(argv)
    began = time.perf_counter()
    rows = []
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        for gear, ecc in (
            ("ring", False),
            ("ring", True),
            ("sun", False),
            ("sun", True),
            ("planet", False),
            ("planet", True),
        ):
            row = run(gear, ecc, seed)
            rows.append(row)
            ok = row["got"] == row["expected"]
            err = "" if row["loss_error"] is None else f" loss error {row['loss_error']:+.4f}"
            print(
                f"seed {seed} {row['case']:<55} expected {row['expected']} got {row['got']}"
                f" {'ok' if ok else 'WRONG'}{err} covered {row['covered']} "
                f"{row['seconds']:.1f} s",
                flush=True,
            )
    right = sum(r["got"] == r["expected"] for r in rows)
    errors = [abs(r["loss_error"]) for r in rows if r["loss_error"] is not None]
    covered = [r["covered"] for r in rows if r["covered"] is not None]
    fitted = [r for r in rows if r["expected"][1] != "planet"]
    fitted_right = sum(r["got"] == r["expected"] for r in fitted)
    print(
        f"runs={len(rows)} right={right} right_sun_and_ring={fitted_right}/{len(fitted)} "
        f"loss_abs_error_max={max(errors) if errors else float('nan'):.4f} "
        f"coverage={sum(covered)}/{len(covered)} "
        f"seconds_median={statistics.median(r['seconds'] for r in rows):.1f} "
        f"wall_s={time.perf_counter() - began:.0f}"
    )


if __name__ == "__main__":
    main()
