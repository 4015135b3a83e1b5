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

``--family realistic``: the same cases on ``realistic/healthy`` (the translational-torsional
model, planets off their nominal positions, the scenario's encoder: an 80 MHz counter, a
2 urad rms line pattern, 2 ns jitter, plus 0.001 rad/s of IAS noise), the eccentricity as the
sun's offset (15-30 um at any phase, a transmission error), identified against
``realistic/healthy`` through a calibration of the encoder made first from a 40-turn no-load
recording (``planetias encoder-calibrate``), as a user would.

Run: ``python benchmarks/identify_fault_gears.py [--seeds 2] [--first-seed 1] [--family
paper|realistic]``. The last line holds key=value pairs.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from identify_realistic import calibrate  # the same calibration, by the same commands

import planetias

ENCODER = {
    "simulation.carrier_revolutions": 10,
    "encoder.ias_noise_rad_per_s": 0.002,
    "encoder.timing_jitter_ns": 10,
}
REALISTIC_ENCODER = {"simulation.carrier_revolutions": 10, "encoder.ias_noise_rad_per_s": 0.001}
ECCENTRICITY = {  # family: model, its size key, the truth's name, the size's range drawn
    "paper": ("modulation", "depth", "depth", 0.35, 0.6),
    "realistic": ("transmission_error", "eccentricity_um", "offset", 15.0, 30.0),
}
TEETH = {"sun": 21, "ring": 84, "planet": 31}
SCENARIOS = {"sun": "paper/sun_fault", "ring": "paper/ring_fault", "planet": "paper/planet_fault"}


def case(gear: str, with_eccentricity: bool, seed: int, family: str = "paper") -> tuple:
    """The overrides of one drawn case and its truth."""
    rng = np.random.default_rng(9000 + 7 * seed + len(gear) + 3 * with_eccentricity)
    loss = float(rng.uniform(0.1, 0.4))
    tooth = int(rng.integers(0, TEETH[gear]))
    if family == "realistic":
        over = dict(REALISTIC_ENCODER, **{"encoder.seed": 100 + seed})
    else:
        over = dict(ENCODER)
    over[f"condition.{gear}_fault.stiffness_loss"] = loss
    over[f"condition.{gear}_fault.tooth"] = tooth
    truth = {"gear": gear, "loss": loss, "tooth": tooth, "verdict": "localized fault"}
    if gear == "planet":
        over["condition.planet_fault.planet"] = int(rng.integers(0, 3))
    if with_eccentricity:
        model, key, name, low, high = ECCENTRICITY[family]
        size, phase = float(rng.uniform(low, high)), float(rng.uniform(0.0, 360.0))
        over.update(
            {
                "condition.sun_eccentricity.model": model,
                f"condition.sun_eccentricity.{key}": size,
                "condition.sun_eccentricity.phase_deg": phase,
            }
        )
        truth.update({name: size, "phase": phase, "verdict": "both"})
    return over, truth


def run(gear, with_eccentricity, seed, calibration=None) -> dict:
    """One case: recorded, identified (through ``calibration`` on the realistic family)."""
    family = "paper" if calibration is None else "realistic"
    over, truth = case(gear, with_eccentricity, seed, family)
    if calibration is None:
        recording = planetias.record(planetias.load_scenario(SCENARIOS[gear], over), seed=seed)
        began = time.perf_counter()
        doc = planetias.identify(recording, "paper/healthy").to_dict()
    else:
        recording = planetias.record(planetias.load_scenario("realistic/healthy", over))
        began = time.perf_counter()
        doc = planetias.identify(recording, "realistic/healthy", encoder=calibration).to_dict()
    seconds = time.perf_counter() - began
    loss = doc["tooth_stiffness_loss"]
    size = ""
    if with_eccentricity:
        size = f" offset {truth['offset']:.1f} um" if "offset" in truth else ""
        size = size or f" depth {truth['depth']:.3f}"
    row = {
        "case": f"{gear} loss {truth['loss']:.3f} tooth {truth['tooth']}"
        + (f"{size} phase {truth['phase']:.1f}" if with_eccentricity else ""),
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
    parser.add_argument("--family", choices=("paper", "realistic"), default="paper")
    args = parser.parse_args(argv)
    began = time.perf_counter()
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        calibration = None if args.family == "paper" else calibrate(Path(folder))
        _cases(args, rows, calibration)
    _summary(rows, began)


def _cases(args, rows: list, calibration) -> None:
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        for gear, ecc in (
            ("ring", False),
            ("ring", True),
            ("sun", False),
            ("sun", True),
            ("planet", False),
            ("planet", True),
        ):
            row = run(gear, ecc, seed, calibration)
            rows.append(row)
            ok = row["got"] == row["expected"]
            err = "" if row["loss_error"] is None else f" loss error {row['loss_error']:+.4f}"
            print(
                f"seed {seed} {row['case']:<55} expected {row['expected']} got {row['got']}"
                f" {'ok' if ok else 'WRONG'}{err} covered {row['covered']} "
                f"{row['seconds']:.1f} s",
                flush=True,
            )


def _summary(rows: list, began: float) -> None:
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
