"""Identification benchmark: Monte Carlo on recordings of three gear sets.

For each gear set (``--gearset``: the paper's three planets, four planets on teeth 20/30/80,
five on 30/22/75; 40/20/80 hides the eccentricity), each condition and each seed, a 10-carrier-
revolution recording at 2500 PPR is made the way ``planetias record`` makes it (the simulator's
CVODES record at 16 samples a line, crossings on a cubic Hermite interpolant, then the
encoder's artefacts: 0.002 rad/s of white IAS noise and 10 ns of timing jitter, 2.8e-3 rad/s
rms per interval) and identified from the gear set's healthy scenario
(``planetias.estimation.Identifier``, periodic mode, default settings). For the paper's set the
condition is the shipped scenario's (loss 0.3 on tooth 0, depth 0.5 at 0 deg); for the others
it is drawn per seed (loss 0.1-0.4 on any tooth, depth 0.3-0.6 at any phase), values nobody
tuned to.

Reported: each run's verdict and errors; per condition the bias and spread of the loss, the
depth and the phase (modulo 360/N); how often the 95 % intervals hold the truth, quantity by
quantity; the wall and CPU time per identification (the identifier is built once per process
and timed apart: ``build_s``, its model floor included).

Task graph: each run is one task of :func:`planetias.scenarios.batch.engine.run_tasks`
(:func:`run_task`); ``--workers N`` runs them on a Dask ``LocalCluster`` of N processes
(``pip install -e '.[fleet]'``), each building its identifiers once.

Run: ``python benchmarks/identify.py [--gearset paper] [--seeds 5] [--conditions A,B]
[--first-seed K] [--workers N]``. The last line holds key=value pairs.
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

import numpy as np

from planetias.estimation import Identifier, MeasuredIAS
from planetias.model.dynamics import PARAMETER_NAMES, PlanetaryModel
from planetias.model.encoder_edges import FIRST_EDGE_LINE, ideal_edge_times
from planetias.scenarios.batch.engine import Task, run_tasks, text_hash
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.recordings.recording_io import simulated_recording

CONDITIONS = {
    "healthy": "healthy",
    "sun_fault": "localized fault",
    "sun_eccentricity": "eccentricity",
    "sun_fault_eccentricity": "both",
}
GEARSETS = {
    "paper": [],
    "four": [
        "gearset.planets=4",
        "gearset.teeth.sun=20",
        "gearset.teeth.planet=30",
        "gearset.teeth.ring=80",
    ],
    "five": [
        "gearset.planets=5",
        "gearset.teeth.sun=30",
        "gearset.teeth.planet=22",
        "gearset.teeth.ring=75",
    ],
}
NOISE = ["encoder.ias_noise_rad_per_s=0.002", "encoder.timing_jitter_ns=10"]
REVOLUTIONS = 10
PPR = 2500
_IDENTIFIERS: dict = {}  # this process's identifiers: gear set -> (Identifier, build [s])


def wrap(error: float, period: float) -> float:
    return (error + period / 2.0) % period - period / 2.0


def drawn_condition(gearset: str, name: str, seed: int) -> list[str]:
    """The condition's overrides: the shipped values for the paper's set, else drawn."""
    if gearset == "paper":
        return []
    rng = np.random.default_rng(seed)
    teeth = int(next(o for o in GEARSETS[gearset] if "teeth.sun" in o).split("=")[1])
    out = []
    if "fault" in name:
        out += [
            f"condition.sun_fault.stiffness_loss={rng.uniform(0.1, 0.4):.4f}",
            f"condition.sun_fault.tooth={int(rng.integers(teeth))}",
        ]
    if "eccentricity" in name:
        out += [
            f"condition.sun_eccentricity.depth={rng.uniform(0.3, 0.6):.4f}",
            f"condition.sun_eccentricity.phase_deg={rng.uniform(0.0, 360.0):.2f}",
        ]
    return out


def recording(gearset: str, name: str, seed: int) -> tuple:
    overrides = [
        *GEARSETS[gearset],
        *NOISE,
        f"simulation.carrier_revolutions={REVOLUTIONS}",
        *drawn_condition(gearset, name, seed),
    ]
    scenario = load_scenario(f"paper/{name}", overrides=overrides)
    model = PlanetaryModel(scenario.parameters)
    times = ideal_edge_times(model, scenario.simulation, PPR)
    e = scenario.encoder
    rec = simulated_recording(
        times,
        PPR,
        timing_jitter_s=e.timing_jitter_s,
        ias_noise_rad_per_s=e.ias_noise_rad_per_s,
        seed=seed,
    )
    source = f"{gearset}/{name}/{seed}"
    data = MeasuredIAS.from_pulse_times(
        rec.pulse_times, PPR, first_line=FIRST_EDGE_LINE, source=source
    )
    return data, dict(zip(PARAMETER_NAMES, model.nominal_parameters, strict=True))


def check(result, truth: dict) -> dict:
    """Errors and interval coverage of one identification."""
    est = result.estimates
    depth_true = math.hypot(truth["eccentricity_a"], truth["eccentricity_b"])
    phase_true = math.degrees(math.atan2(truth["eccentricity_b"], truth["eccentricity_a"]))
    row = {"verdict": result.verdict, "iterations": result.iterations}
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
    row["alternatives"] = len(result.alternatives)
    return row


def run_task(gearset: str, name: str, seed: int) -> dict:
    """One run (a task): the recording, identified and checked; the process's identifier of
    the gear set is built by its first task (``build_s``, None in the later ones) and kept."""
    built = gearset not in _IDENTIFIERS
    if built:
        base = load_scenario("paper/healthy", GEARSETS[gearset])
        start = time.perf_counter()
        identifier = Identifier(base.parameters, base.simulation, PPR)
        _ = identifier.floor
        _IDENTIFIERS[gearset] = (identifier, time.perf_counter() - start)
    identifier, build_s = _IDENTIFIERS[gearset]
    data, truth = recording(gearset, name, seed)
    wall, cpu = time.perf_counter(), time.process_time()
    result = identifier.identify(data)
    row = {
        **check(result, truth),
        "fit_s": time.perf_counter() - wall,
        "cpu_s": time.process_time() - cpu,
        "build_s": build_s if built else None,
    }
    return row


def run_all(runs: list, workers: int) -> tuple[list, float]:
    """Every ``(gearset, name, seed)`` run as one task: the rows in order, the wall time [s].

    The task is :func:`run_task` of this file imported as the module ``identify`` (its folder
    is on ``sys.path``, in the workers through ``PYTHONPATH``): Dask pickles it by reference, so
    that a worker imports the file once and keeps its identifiers.
    """
    here = Path(__file__).resolve()
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(here.parent), *filter(None, [os.environ.get("PYTHONPATH")])]
    )
    sys.path.insert(0, str(here.parent))
    task = importlib.import_module(here.stem).run_task
    tasks = [
        Task(
            f"{gearset}-{name}-{seed}",
            text_hash(gearset, name, seed, REVOLUTIONS, NOISE, PPR),
            task,
            (gearset, name, seed),
        )
        for gearset, name, seed in runs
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


def print_row(label: str, row: dict) -> None:
    if row["status"] != "ok":
        print(f"{label}: error: {row['error']}", flush=True)
        return
    held = sum(ok for _, ok in row["covered"])
    print(
        f"{label}: {row['verdict']:15s} loss {row['tooth_stiffness_loss']:+.4f} "
        f"depth {row['eccentricity_depth']:+.4f} phase {row.get('phase_deg', math.nan):+.2f} "
        f"deg ({row.get('phase_z', math.nan):+.2f} sd)  {row['fit_s']:.1f} s, "
        f"{row['cpu_s']:.1f} CPU s, {row['iterations']} it, covered {held}/"
        f"{len(row['covered'])}, alternatives {row['alternatives']}",
        flush=True,
    )


def summarise(rows: list, key: str):
    values = [r[key] for r in rows if key in r]
    if not values:
        return None
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else 0.0)


def report(runs, rows, args, wall_s) -> int:
    """Print the summary and the key=value line; 1 if a verdict is wrong or a run failed."""
    planets = {"paper": 3, "four": 4, "five": 5}[args.gearset]
    by_name: dict = {}
    for (_, name, seed), row in zip(runs, rows, strict=True):
        print_row(f"{args.gearset}/{name:22s} seed {seed}", row)
        by_name.setdefault(name, []).append(row)
    ok = [r for r in rows if r["status"] == "ok"]
    print(
        f"\n{'condition':24s} verdict  loss bias±sd        depth bias±sd       phase bias±sd [deg]"
    )
    for name, rows_of in by_name.items():
        right = sum(r.get("verdict") == CONDITIONS[name] for r in rows_of)
        parts = []
        for key in ("tooth_stiffness_loss", "eccentricity_depth", "phase_deg"):
            s = summarise([r for r in rows_of if r["status"] == "ok"], key)
            parts.append("-" if s is None else f"{s[0]:+.2e}±{s[1]:.1e}")
        print(f"{name:24s} {right}/{len(rows_of)}     {parts[0]:19s} {parts[1]:19s} {parts[2]}")
    coverage: dict = {}
    for r in ok:
        for key, held in r["covered"]:
            coverage.setdefault(key, []).append(held)
    print()
    for key, held in coverage.items():
        print(f"95 % interval coverage of {key}: {sum(held)}/{len(held)} ({_ratio(held)})")
    verdicts = sum(r.get("verdict") == CONDITIONS[n] for n, rs in by_name.items() for r in rs)
    loss_err = [abs(r["tooth_stiffness_loss"]) for r in ok if "fault" in r["name"]]
    phase_err = [abs(r["phase_deg"]) for r in ok if "phase_deg" in r]
    seconds = [r["fit_s"] for r in ok] or [math.nan]
    cpu = [r["cpu_s"] for r in ok] or [math.nan]
    build_s = max((r["build_s"] for r in ok if r.get("build_s") is not None), default=math.nan)
    of_condition = ("tooth_stiffness_loss", "eccentricity_depth", "eccentricity_phase_deg")
    condition = [h for k, hs in coverage.items() if k in of_condition for h in hs]
    failed = len(rows) - len(ok)
    print(f"\nworkers={args.workers} tasks={len(runs)} failed={failed} wall_s={wall_s:.1f}")
    print(
        f"gearset={args.gearset} planets={planets} runs={len(rows)} verdicts_right={verdicts} "
        f"build_s={build_s:.2f} seconds_median={statistics.median(seconds):.2f} "
        f"seconds_max={max(seconds):.2f} cpu_median={statistics.median(cpu):.2f} "
        f"cpu_max={max(cpu):.2f} loss_abs_error_max={max(loss_err, default=math.nan):.2e} "
        f"phase_abs_error_max_deg={max(phase_err, default=math.nan):.3f} "
        f"coverage_condition={_ratio(condition)} "
        f"coverage_all={_ratio([h for hs in coverage.values() for h in hs])}"
    )
    return 0 if verdicts == len(rows) and not failed else 1


def _ratio(flags: list) -> str:
    return f"{sum(flags) / len(flags):.3f}" if flags else "nan"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gearset", choices=tuple(GEARSETS), default="paper")
    parser.add_argument("--seeds", type=int, default=5, help="recordings per condition")
    parser.add_argument("--conditions", default=",".join(CONDITIONS), help="comma-separated")
    parser.add_argument("--first-seed", type=int, default=1, help="seeds 1000 + K onwards")
    parser.add_argument("--workers", type=int, default=1, help="Dask worker processes")
    args = parser.parse_args()
    chosen = [c.strip() for c in args.conditions.split(",") if c.strip()]
    if not chosen or any(c not in CONDITIONS for c in chosen):
        parser.error(f"--conditions {args.conditions!r}: choose from {', '.join(CONDITIONS)}")
    if args.workers < 1 or args.seeds < 1:
        parser.error("--workers and --seeds: at least 1")
    seeds = range(1000 + args.first_seed, 1000 + args.first_seed + args.seeds)
    runs = [(args.gearset, name, seed) for seed in seeds for name in chosen]
    rows, wall_s = run_all(runs, args.workers)
    for (_, name, _), row in zip(runs, rows, strict=True):
        row["name"] = name
    return report(runs, rows, args, wall_s)


if __name__ == "__main__":
    sys.exit(main())
