"""Identification benchmark: Monte Carlo twin experiments on the paper's four scenarios.

For each of the four conditions (healthy, sun_fault, sun_eccentricity, sun_fault_eccentricity)
and each seed, a 10-carrier-revolution recording at 2500 PPR is simulated and identified from
the scenario's healthy start (``planetias.estimation.Identifier``, periodic mode, default
settings). Reported per condition and overall: the verdict's accuracy, the bias and spread of
the tooth stiffness loss, the eccentricity depth and the phase (modulo 120 degrees), how often
the 95 % intervals hold the truth, and the time per identification (the identifier is built
once: its model and JIT compilation are timed separately).

Noise. The shipped scenarios have an ideal encoder; the benchmark adds, through the scenario
overrides ``encoder.ias_noise_rad_per_s=0.002`` and ``encoder.timing_jitter_ns=10``, white IAS
noise of 0.002 rad/s rms and 10 ns rms of jitter on every edge (2.8e-3 rad/s rms per interval
together; the IAS fluctuation itself is 0.04-0.05 rad/s rms). Line-spacing error and counter
quantization are left out (a line error repeats every revolution and is not noise; see
docs/performance.md, section 3).

Pulse times. The ideal edge times come from the fit's own encoder model,
``planetias.estimation.ideal_pulse_times`` (line crossings within 1.1e-5 rad/s of a 64-times
finer integration), and the artefacts from ``planetias.scenarios.recording_io.
simulated_recording`` (what ``planetias record`` applies). ``Solution.carrier_pulse_times()``,
which ``planetias record`` uses at 4 samples a line, finds the crossings on a cubic Hermite
interpolant of the simulated record (9.2e-6 rad/s rms from crossings on a finer grid; it
interpolated linearly at one sample a line until December 2026 and was 5.8e-3 off);
``--record-check`` identifies such recordings too.

Run: ``python benchmarks/identify.py [--seeds 5] [--record-check] [--conditions A,B]
[--first-seed K]`` (about 7 minutes on two
cores for 4 x 5 recordings). The last line holds key=value pairs.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

from planetias.estimation import Identifier, MeasuredIAS, ideal_pulse_times
from planetias.model.dynamics import PARAMETER_NAMES, PlanetaryModel
from planetias.model.encoder_edges import ideal_edge_times
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.recording_io import simulated_recording

CONDITIONS = {
    "healthy": "healthy",
    "sun_fault": "localized fault",
    "sun_eccentricity": "eccentricity",
    "sun_fault_eccentricity": "both",
}
NOISE = ["encoder.ias_noise_rad_per_s=0.002", "encoder.timing_jitter_ns=10"]
REVOLUTIONS = 10
PPR = 2500


def wrap(error: float, period: float) -> float:
    return (error + period / 2.0) % period - period / 2.0


def recording(identifier, name: str, seed: int, exact: bool = True) -> tuple:
    scenario = load_scenario(
        f"paper/{name}", overrides=[*NOISE, f"simulation.carrier_revolutions={REVOLUTIONS}"]
    )
    model = PlanetaryModel(scenario.parameters)
    truth = model.nominal_parameters
    intervals = REVOLUTIONS * PPR
    if exact:
        times = ideal_pulse_times(identifier.integrators, truth, intervals, first_line=2)
    else:  # as planetias record does
        times = ideal_edge_times(PlanetaryModel(scenario.parameters), scenario.simulation, PPR)
    e = scenario.encoder
    rec = simulated_recording(
        times,
        PPR,
        counter_clock_Hz=e.counter_clock_Hz,
        line_error_rms_rad=e.line_error_rms_rad,
        timing_jitter_s=e.timing_jitter_s,
        ias_noise_rad_per_s=e.ias_noise_rad_per_s,
        seed=seed,
    )
    data = MeasuredIAS.from_pulse_times(rec.pulse_times, PPR, first_line=2, source=f"{name}/{seed}")
    return data, dict(zip(PARAMETER_NAMES, truth, strict=True))


def check(result, truth: dict) -> dict:
    """Errors and interval coverage of one identification."""
    est = result.estimates
    depth_true = math.hypot(truth["eccentricity_a"], truth["eccentricity_b"])
    phase_true = math.degrees(math.atan2(truth["eccentricity_b"], truth["eccentricity_a"]))
    row = {"verdict": result.verdict, "seconds": result.seconds, "iterations": result.iterations}
    covered = []
    for key, true in (
        ("tooth_stiffness_loss", truth["stiffness_loss"]),
        ("eccentricity_depth", depth_true),
    ):
        e = est[key]
        row[key] = e.value - true
        covered.append((key, e.ci95[0] <= true <= e.ci95[1]))
    phase = est["eccentricity_phase_deg"]
    if phase.value is not None and depth_true > 0:
        err = wrap(phase.value - phase_true, result.symmetry.phase_period_deg)
        row["phase_deg"] = err
        row["phase_z"] = err / phase.std if phase.std else math.nan
        low, high = phase.ci95
        covered.append(("eccentricity_phase_deg", low - phase.value <= err <= high - phase.value))
    for key in ("input_speed", "load_torque", "mesh_damping_ratio"):
        e = est[key]
        row[key] = e.value - truth[key]
        covered.append((key, e.ci95[0] <= truth[key] <= e.ci95[1]))
    row["covered"] = covered
    return row


def summarise(rows: list, key: str) -> tuple[float, float] | None:
    values = [r[key] for r in rows if key in r]
    if not values:
        return None
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else 0.0)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="recordings per condition")
    parser.add_argument(
        "--record-check",
        action="store_true",
        help="also identify one recording made like planetias record",
    )
    parser.add_argument(
        "--conditions",
        default=",".join(CONDITIONS),
        help="comma-separated subset of the four scenarios (default: all)",
    )
    parser.add_argument(
        "--first-seed", type=int, default=1, help="first seed (recording seed 1000 + it)"
    )
    args = parser.parse_args()
    chosen = [c.strip() for c in args.conditions.split(",") if c.strip()]
    unknown = [c for c in chosen if c not in CONDITIONS]
    if unknown or not chosen:
        parser.error(f"--conditions {args.conditions!r}: choose from {', '.join(CONDITIONS)}")
    base = load_scenario("paper/healthy")
    start = time.perf_counter()
    identifier = Identifier(base.parameters, base.simulation, PPR)
    build_s = time.perf_counter() - start
    print(f"identifier built in {build_s:.1f} s (model, JIT compilation)", flush=True)
    rows_by = {name: [] for name in chosen}
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        for name in chosen:
            data, truth = recording(identifier, name, 1000 + seed)
            result = identifier.identify(data)
            row = check(result, truth)
            rows_by[name].append(row)
            held = sum(ok for _, ok in row["covered"])
            print(
                f"{name:24s} seed {seed}: {row['verdict']:15s} "
                f"loss {row['tooth_stiffness_loss']:+.4f} "
                f"depth {row['eccentricity_depth']:+.4f} phase "
                f"{row.get('phase_deg', float('nan')):+.2f} deg "
                f"({row.get('phase_z', float('nan')):+.2f} sd)  {row['seconds']:.1f} s "
                f"{row['iterations']} it  covered {held}/{len(row['covered'])}",
                flush=True,
            )
    all_rows = [r for rows in rows_by.values() for r in rows]
    print()
    print(f"{'condition':24s} verdict  loss bias±sd        depth bias±sd       phase bias±sd [deg]")
    for name, rows in rows_by.items():
        right = sum(r["verdict"] == CONDITIONS[name] for r in rows)
        parts = []
        for key in ("tooth_stiffness_loss", "eccentricity_depth", "phase_deg"):
            s = summarise(rows, key)
            parts.append("-" if s is None else f"{s[0]:+.2e}±{s[1]:.1e}")
        print(f"{name:24s} {right}/{len(rows)}     {parts[0]:19s} {parts[1]:19s} {parts[2]}")
    coverage = {}
    for r in all_rows:
        for key, ok in r["covered"]:
            coverage.setdefault(key, []).append(ok)
    print()
    for key, oks in coverage.items():
        print(f"95 % interval coverage of {key}: {sum(oks)}/{len(oks)}")
    seconds = [r["seconds"] for r in all_rows]
    verdicts = sum(r["verdict"] == CONDITIONS[n] for n, rows in rows_by.items() for r in rows)
    loss_err = [
        abs(r["tooth_stiffness_loss"]) for n, rows in rows_by.items() for r in rows if "fault" in n
    ]
    phase_err = [abs(r["phase_deg"]) for r in all_rows if "phase_deg" in r]
    condition_cov = [
        ok
        for k, oks in coverage.items()
        if k in ("tooth_stiffness_loss", "eccentricity_depth", "eccentricity_phase_deg")
        for ok in oks
    ]
    all_cov = [ok for oks in coverage.values() for ok in oks]
    if args.record_check:
        print("\nrecordings made like planetias record (Solution.carrier_pulse_times), seed 1001:")
        for name in chosen:
            data, truth = recording(identifier, name, 1001, exact=False)
            result = identifier.identify(data)
            row = check(result, truth)
            print(
                f"{name:24s} verdict {row['verdict']:15s} "
                f"loss error {row['tooth_stiffness_loss']:+.4f}, "
                f"depth error {row['eccentricity_depth']:+.4f}, "
                f"load error {row['load_torque']:+.3f} N m, residual rms "
                f"{result.residual_rms:.4g} rad/s against noise {result.quality.noise_rms:.4g}",
                flush=True,
            )
    print(
        f"runs={len(all_rows)} verdicts_right={verdicts} build_s={build_s:.2f} "
        f"seconds_median={statistics.median(seconds):.1f} seconds_max={max(seconds):.1f} "
        f"loss_abs_error_max={max(loss_err, default=math.nan):.2e} "
        f"phase_abs_error_max_deg={max(phase_err, default=math.nan):.3f} "
        f"coverage_condition={sum(condition_cov) / len(condition_cov):.3f} "
        f"coverage_all={sum(all_cov) / len(all_cov):.3f}"
    )
    return 0 if verdicts == len(all_rows) and max(seconds) < 60 else 1


if __name__ == "__main__":
    sys.exit(main())
