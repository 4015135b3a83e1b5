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

Task graph. Each (condition, seed) run, recording and identification, is one task of
:func:`planetias.scenarios.batch_engine.run_tasks` (:func:`twin_task`). ``--workers 1`` (the
default) runs them one after another in this process, the identification's finite differences
on its two threads; ``--workers N`` runs them on a Dask ``LocalCluster`` of N worker processes
(``pip install -e '.[fleet]'``), each identification on ``cores // N`` threads. Each process
builds its identifier once and keeps it for all its tasks. The recordings depend only on the
condition and the seed, so the per-run lines and the last line are the same whatever N, but
for the times (``build_s`` is then the slowest worker's build); a line before the last gives
the workers and the wall time of all the runs.

Run: ``python benchmarks/identify.py [--seeds 5] [--record-check] [--conditions A,B]
[--first-seed K] [--workers N]`` (about 7 minutes on two cores for 4 x 5 recordings). The
last line holds key=value pairs.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from planetias.batch_task import task_threads
from planetias.estimation import IdentificationSettings, Identifier, MeasuredIAS, ideal_pulse_times
from planetias.model.dynamics import PARAMETER_NAMES, PlanetaryModel
from planetias.model.encoder_edges import ideal_edge_times
from planetias.scenarios.batch_engine import Task, run_tasks, text_hash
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
RECORD_CHECK_SEED = 1001
_IDENTIFIERS: dict = {}  # this process's identifiers: threads -> (Identifier, build [s])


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
    row = {"verdict": result.verdict, "fit_s": result.seconds, "iterations": result.iterations}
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


def twin_task(name: str, seed: int, exact: bool, threads: int) -> dict:
    """One run (a task): the recording of ``paper/NAME`` with ``seed``, identified and checked.

    The process's identifier of the healthy set is built by its first task (``build_s``, None
    in the later ones) and kept. ``exact=False`` makes the recording as ``planetias record``
    does and adds the fit's residual and the recording's noise [rad/s].
    """
    built = threads not in _IDENTIFIERS
    if built:
        base = load_scenario("paper/healthy")
        start = time.perf_counter()
        settings = IdentificationSettings(threads=threads)
        identifier = Identifier(base.parameters, base.simulation, PPR, settings)
        _IDENTIFIERS[threads] = (identifier, time.perf_counter() - start)
    identifier, build_s = _IDENTIFIERS[threads]
    data, truth = recording(identifier, name, seed, exact)
    result = identifier.identify(data)
    row = {**check(result, truth), "build_s": build_s if built else None}
    if not exact:
        row.update(residual_rms=result.residual_rms, noise_rms=result.quality.noise_rms)
    return row


def run_all(runs: list, workers: int) -> tuple[list, float]:
    """Every ``(name, seed, exact)`` run as one task: the rows in order, the wall time [s].

    The task is :func:`twin_task` of this file imported as the module ``identify`` (its
    folder is on ``sys.path``, in the workers through ``PYTHONPATH``): Dask pickles it by
    reference, so that a worker imports the file once and keeps its identifier (a function of
    ``__main__`` would be sent by value, with a fresh identifier cache each time).
    """
    here = Path(__file__).resolve()
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(here.parent), *filter(None, [os.environ.get("PYTHONPATH")])]
    )
    sys.path.insert(0, str(here.parent))
    task = importlib.import_module(here.stem).twin_task
    threads = IdentificationSettings().threads if workers == 1 else task_threads(workers)
    tasks = [
        Task(
            f"{name}-{seed}{'' if exact else '-record'}",
            text_hash(name, seed, exact, REVOLUTIONS, NOISE, PPR),
            task,
            (name, seed, exact, threads),
        )
        for name, seed, exact in runs
    ]
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="identify-benchmark-") as folder:
        docs = run_tasks(
            tasks,
            folder,
            workers=0 if workers == 1 else workers,
            parquet=False,
            label="identify",
            table=(_table_row, {"name": "string", "status": "string", "verdict": "string"}),
        )
    return [_row(doc) for doc in docs], time.perf_counter() - start


def _table_row(doc: dict) -> dict:
    return {k: doc.get(k) for k in ("name", "status", "verdict")}


def _row(doc: dict) -> dict:
    """A result document back to a row: non-finite floats from their strings, else as is."""
    row = {k: float(v) if v in ("nan", "inf", "-inf") else v for k, v in doc.items()}
    return {**row, "covered": [tuple(c) for c in row.get("covered", [])]}


def print_row(name: str, seed: int, row: dict) -> None:
    if row["status"] != "ok":
        print(f"{name:24s} seed {seed}: error: {row['error']}", flush=True)
        return
    held = sum(ok for _, ok in row["covered"])
    print(
        f"{name:24s} seed {seed}: {row['verdict']:15s} "
        f"loss {row['tooth_stiffness_loss']:+.4f} "
        f"depth {row['eccentricity_depth']:+.4f} phase "
        f"{row.get('phase_deg', float('nan')):+.2f} deg "
        f"({row.get('phase_z', float('nan')):+.2f} sd)  {row['fit_s']:.1f} s "
        f"{row['iterations']} it  covered {held}/{len(row['covered'])}",
        flush=True,
    )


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
    parser.add_argument(
        "--workers",
        type=int,
        default=1,
        help="Dask worker processes (default 1: serial, in this process)",
    )
    args = parser.parse_args()
    chosen = [c.strip() for c in args.conditions.split(",") if c.strip()]
    unknown = [c for c in chosen if c not in CONDITIONS]
    if unknown or not chosen:
        parser.error(f"--conditions {args.conditions!r}: choose from {', '.join(CONDITIONS)}")
    if args.workers < 1:
        parser.error(f"--workers {args.workers}: at least 1")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    runs = [(name, 1000 + seed, True) for seed in seeds for name in chosen]
    if args.record_check:
        runs += [(name, RECORD_CHECK_SEED, False) for name in chosen]
    rows, wall_s = run_all(runs, args.workers)
    build_s = max((r["build_s"] for r in rows if r.get("build_s") is not None), default=math.nan)
    print(f"identifier built in {build_s:.1f} s (model, JIT compilation)", flush=True)
    rows_by = {name: [] for name in chosen}
    for (name, seed, exact), row in zip(runs, rows, strict=True):
        if exact:
            print_row(name, seed - 1000, row)
            rows_by[name].append(row)
    failed = sum(r["status"] != "ok" for r in rows)
    all_rows = [r for rows in rows_by.values() for r in rows if r["status"] == "ok"]
    print()
    print(f"{'condition':24s} verdict  loss bias±sd        depth bias±sd       phase bias±sd [deg]")
    for name, rows_of in rows_by.items():
        right = sum(r.get("verdict") == CONDITIONS[name] for r in rows_of)
        ok = [r for r in rows_of if r["status"] == "ok"]
        parts = []
        for key in ("tooth_stiffness_loss", "eccentricity_depth", "phase_deg"):
            s = summarise(ok, key)
            parts.append("-" if s is None else f"{s[0]:+.2e}±{s[1]:.1e}")
        print(f"{name:24s} {right}/{len(rows_of)}     {parts[0]:19s} {parts[1]:19s} {parts[2]}")
    coverage = {}
    for r in all_rows:
        for key, ok in r["covered"]:
            coverage.setdefault(key, []).append(ok)
    print()
    for key, oks in coverage.items():
        print(f"95 % interval coverage of {key}: {sum(oks)}/{len(oks)}")
    seconds = [r["fit_s"] for r in all_rows] or [math.nan]
    verdicts = sum(
        r.get("verdict") == CONDITIONS[n] for n, rows_of in rows_by.items() for r in rows_of
    )
    loss_err = [
        abs(r["tooth_stiffness_loss"])
        for n, rows_of in rows_by.items()
        for r in rows_of
        if "fault" in n and r["status"] == "ok"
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
        for (name, _, exact), row in zip(runs, rows, strict=True):
            if exact:
                continue
            if row["status"] != "ok":
                print(f"{name:24s} error: {row['error']}", flush=True)
                continue
            print(
                f"{name:24s} verdict {row['verdict']:15s} "
                f"loss error {row['tooth_stiffness_loss']:+.4f}, "
                f"depth error {row['eccentricity_depth']:+.4f}, "
                f"load error {row['load_torque']:+.3f} N m, residual rms "
                f"{row['residual_rms']:.4g} rad/s against noise {row['noise_rms']:.4g}",
                flush=True,
            )
    total = sum(map(len, rows_by.values()))
    print(f"workers={args.workers} tasks={len(runs)} failed={failed} wall_s={wall_s:.1f}")
    print(
        f"runs={total} verdicts_right={verdicts} "
        f"build_s={build_s:.2f} "
        f"seconds_median={statistics.median(seconds):.1f} seconds_max={max(seconds):.1f} "
        f"loss_abs_error_max={max(loss_err, default=math.nan):.2e} "
        f"phase_abs_error_max_deg={max(phase_err, default=math.nan):.3f} "
        f"coverage_condition={_ratio(condition_cov)} coverage_all={_ratio(all_cov)}"
    )
    return 0 if verdicts == total and not failed and max(seconds) < 60 else 1


def _ratio(flags: list) -> str:
    return f"{sum(flags) / len(flags):.3f}" if flags else "nan"


if __name__ == "__main__":
    sys.exit(main())
