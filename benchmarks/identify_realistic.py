"""Does ``planetias identify`` recover the sun's offset, its phase and a fault on realistic
recordings? (issue 12)

The way a user gets there, command by command (subprocesses of the installed ``planetias``):

1. ``planetias record realistic/healthy --set operating.load_torque_Nm=0`` (40 carrier
   revolutions, its own encoder seed) and ``planetias encoder-calibrate`` on it: the disc's
   line pattern from a no-load run;
2. for every case, ``planetias record`` of ``realistic/sun_eccentricity`` (or
   ``realistic/sun_fault_eccentricity``) with the case's offset, phase, loss, tooth and seed:
   the scenario's own encoder (80 MHz counter, 2 urad rms line pattern, 2 ns jitter) plus
   the case's IAS noise;
3. ``planetias identify REC --scenario realistic/healthy --encoder cal.json --json``: the
   healthy scenario, so that nothing of the truth is given; the eccentricity candidates use
   the offset's transmission error (the default for the translational-torsional model).

Prints one line per case (verdict, offset and phase against the truth, loss, seconds) and a
last line of key=value pairs: verdicts right, the largest offset error [um] and phase error
[deg] among the eccentric cases, and the median time. ``--symmetric`` adds a case on a carrier
without position errors, where the offset cancels to first order: the honest answer there is
an eccentricity not identified, with a bound.

    python benchmarks/identify_realistic.py [--phases 0,77,137,200,251,333] [--revolutions 10]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CASES_FAULT = (0.0, 0.3)


def planetias(*args: str) -> str:
    done = subprocess.run(
        ["planetias", *args], capture_output=True, text=True, check=False, timeout=900
    )
    if done.returncode not in (0, 3):
        raise RuntimeError(f"planetias {' '.join(args)}: {done.stderr.strip()[-400:]}")
    return done.stdout


def wrap(error: float) -> float:
    return (error + 180.0) % 360.0 - 180.0


def case_overrides(case: dict, revolutions: float) -> list[str]:
    out = [
        f"simulation.carrier_revolutions={revolutions}",
        f"condition.sun_eccentricity.eccentricity_um={case['offset_um']}",
        f"condition.sun_eccentricity.phase_deg={case['phase_deg']}",
        f"encoder.seed={case['seed']}",
        f"encoder.ias_noise_rad_per_s={case['noise']}",
    ]
    if case["loss"]:
        out += [
            f"condition.sun_fault.stiffness_loss={case['loss']}",
            f"condition.sun_fault.tooth={case['tooth']}",
        ]
    if case.get("symmetric"):
        out.append("gearset.planet_position_error_deg=[]")
    return [item for o in out for item in ("--set", o)]


def calibrate(folder: Path) -> Path:
    """The realistic encoder's calibration (``folder/cal.json``) from a 40-turn no-load
    recording, by the commands a user runs (step 1 of the module notes)."""
    noload, calibration = folder / "noload.npz", folder / "cal.json"
    planetias(
        "record",
        "realistic/healthy",
        *("--set", "operating.load_torque_Nm=0", "--set", "simulation.carrier_revolutions=40"),
        *("--set", "encoder.seed=5", "--out", str(noload), "-q"),
    )
    planetias(
        "encoder-calibrate",
        str(noload),
        *("--scenario", "realistic/healthy", "--load-torque", "0"),
        *("--out", str(calibration), "-q"),
    )
    return calibration


def run_case(case: dict, folder: Path, calibration: Path, revolutions: float) -> dict:
    scenario = "realistic/sun_fault_eccentricity" if case["loss"] else "realistic/sun_eccentricity"
    rec = folder / f"{case['name']}.npz"
    planetias("record", scenario, *case_overrides(case, revolutions), "--out", str(rec), "-q")
    began = time.perf_counter()
    extra = ["--set", "gearset.planet_position_error_deg=[]"] if case.get("symmetric") else []
    out = planetias(
        "identify",
        str(rec),
        "--scenario",
        "realistic/healthy",
        *extra,
        "--encoder",
        str(calibration),
        "--json",
        "-q",
    )
    seconds = time.perf_counter() - began
    doc = json.loads(out)
    row = {**case, "seconds": seconds, "verdict": doc.get("verdict", "refused")}
    truth = "both" if case["loss"] else "eccentricity"
    row["right"] = row["verdict"] == truth
    if "eccentricity_offset_um" in doc:
        size, phase = doc["eccentricity_offset_um"], doc["eccentricity_phase_deg"]
        row["offset_found"] = size["value"]
        row["offset_interval"] = size["ci95"]
        row["phase_found"] = phase["value"]
        row["phase_note"] = phase["note"]
        if phase["value"] is not None:
            row["offset_error"] = size["value"] - case["offset_um"]
            row["phase_error"] = wrap(phase["value"] - case["phase_deg"])
    if "tooth_stiffness_loss" in doc:
        row["loss_found"] = doc["tooth_stiffness_loss"]["value"]
        row["tooth_found"] = doc.get("fault_tooth")
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--phases", default="0,77,137,200,251,333", help="phases [deg]")
    parser.add_argument("--offset-um", type=float, default=20.0)
    parser.add_argument("--revolutions", type=float, default=10.0)
    parser.add_argument("--noise", type=float, default=1e-3, help="IAS noise [rad/s rms]")
    parser.add_argument("--symmetric", action="store_true", help="add the symmetric carrier")
    args = parser.parse_args()
    phases = [float(p) for p in args.phases.split(",")]
    cases = []
    for k, phase in enumerate(phases):
        for loss in CASES_FAULT:
            cases.append(
                {
                    "name": f"p{phase:g}_l{loss:g}",
                    "offset_um": args.offset_um,
                    "phase_deg": phase,
                    "loss": loss,
                    "tooth": k % 7,
                    "seed": 100 + k,
                    "noise": args.noise,
                }
            )
    if args.symmetric:
        cases.append(
            {
                "name": "symmetric",
                "offset_um": args.offset_um,
                "phase_deg": phases[0],
                "loss": 0.0,
                "tooth": 0,
                "seed": 99,
                "noise": args.noise,
                "symmetric": True,
            }
        )
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        calibration = calibrate(folder)
        rows = []
        for case in cases:
            row = run_case(case, folder, calibration, args.revolutions)
            rows.append(row)
            print(
                f"{row['name']:>14}: {row['verdict']:<16} offset {row.get('offset_found')} "
                f"(err {row.get('offset_error')}), phase {row.get('phase_found')} "
                f"(err {row.get('phase_error')}), loss {row.get('loss_found')} "
                f"tooth {row.get('tooth_found')} (true {case['tooth'] if case['loss'] else '-'})"
                f", {row['seconds']:.1f} s",
                flush=True,
            )
    eccentric = [r for r in rows if not r.get("symmetric") and "offset_error" in r]
    worst_offset = max((abs(r["offset_error"]) for r in eccentric), default=math.nan)
    worst_phase = max((abs(r["phase_error"]) for r in eccentric), default=math.nan)
    graded = [r for r in rows if not r.get("symmetric")]
    summary = {
        "verdicts_right": f"{sum(r['right'] for r in graded)}/{len(graded)}",
        "worst_offset_error_um": worst_offset,
        "worst_phase_error_deg": worst_phase,
        "median_seconds": statistics.median(r["seconds"] for r in rows),
    }
    sym = [r for r in rows if r.get("symmetric")]
    if sym:
        summary["symmetric_verdict"] = sym[0]["verdict"]
        summary["symmetric_offset_interval"] = sym[0].get("offset_interval")
    print(" ".join(f"{k}={v}" for k, v in summary.items()))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
