"""Batch identification on Dask against one after another, the resume, and the compiled cache.

Three measurements, in one run on this machine:

1. **Parallel against serial.** ``--count`` recordings (default 40: the four paper scenarios
   in turn, seeds 1, 2, ..., ``--revolutions`` carrier revolutions at 2500 PPR, 0.002 rad/s
   of IAS noise, made by ``planetias record``) are identified by the batch engine twice, side
   by side in the same run: serially in this process (``workers=0``: the same tasks one after
   another, the identifier built once and reused, the identification on two threads) and on a
   ``LocalCluster`` of ``--workers`` processes (one thread each, one identifier per worker).
   ``parallel_over_serial`` is the ratio of the wall times (target <= 0.6 on two workers);
   the two runs are checked to give the same verdicts.
2. **Kill and rerun.** ``planetias batch`` on the same recordings with ``--workers`` workers,
   killed (SIGKILL to its process group, the workers included) once half the result documents
   exist, then run again: the rerun must compute exactly the recordings not done, leave every
   document written before the kill untouched (same modification time), and end with every
   recording done.
3. **Models compiled once.** In fresh processes: the time from ``python`` to an
   ``Identifier`` with its state integrator ready (what ``identify`` does before its first
   fit), with an empty compiled cache and again with the cache it left (target: the second
   within 1 s of building, no compilation).

Run: ``python benchmarks/batch.py`` (40 recordings: about 25 min on two idle cores);
``--count 12`` for a shorter run. Prints ``key=value`` lines; exit code 1 when a target is
missed. The compiled cache of the run is a temporary folder (``PLANETIAS_CACHE_DIR``), so a
user's cache neither helps nor is touched.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from planetias.batch_task import recording_tasks
from planetias.scenarios.batch.engine import run_tasks
from planetias.scenarios.batch.manifest import items_from_recordings

SCENARIOS = ("healthy", "sun_fault", "sun_eccentricity", "sun_fault_eccentricity")
PLANETIAS = [sys.executable, "-m", "planetias.cli"]


def make_recordings(folder: Path, count: int, revolutions: float) -> list[Path]:
    """``planetias record`` of the paper scenarios in turn, two at a time."""
    jobs = []
    for k in range(count):
        name = SCENARIOS[k % len(SCENARIOS)]
        out = folder / f"{k:02d}_{name}.npz"
        argv = [*PLANETIAS, "record", f"paper/{name}", "--out", str(out), "-q",
                "--seed", str(k + 1),
                "--set", f"simulation.carrier_revolutions={revolutions}",
                "--set", "encoder.ias_noise_rad_per_s=0.002"]  # fmt: skip
        jobs.append((out, argv))
    with ThreadPoolExecutor(2) as pool:
        for done in pool.map(lambda job: subprocess.run(job[1], check=True), jobs):
            assert done.returncode == 0
    return [out for out, _ in jobs]


def timed_batch(recordings, out: Path, workers: int) -> tuple[float, list[dict]]:
    items = items_from_recordings([str(r) for r in recordings], "paper/healthy")
    start = time.perf_counter()
    docs = run_tasks(recording_tasks(items, False), out, workers=workers, quiet=True)
    return time.perf_counter() - start, docs


def kill_and_rerun(recordings, out: Path, workers: int) -> dict:
    argv = [*PLANETIAS, "batch", *map(str, recordings), "--scenario", "paper/healthy",
            "--out", str(out), "--workers", str(workers), "-q"]  # fmt: skip
    process = subprocess.Popen(argv, start_new_session=True)
    half = len(recordings) // 2
    results = out / "results"
    while process.poll() is None:
        if results.is_dir() and len(list(results.glob("*.json"))) >= half:
            os.killpg(process.pid, signal.SIGKILL)
            break
        time.sleep(0.2)
    process.wait()
    before = {p.name: p.stat().st_mtime_ns for p in results.glob("*.json")}
    start = time.perf_counter()
    rerun = subprocess.run(argv[:-1], capture_output=True, text=True)  # not quiet: its log
    seconds = time.perf_counter() - start
    after = {p.name: p.stat().st_mtime_ns for p in results.glob("*.json")}
    computed = len(re.findall(r"^batch: \d+/\d+ done", rerun.stderr, re.M))
    statuses = [json.loads(p.read_text())["status"] for p in results.glob("*.json")]
    return {
        "done_before_kill": len(before),
        "rerun_computed": computed,
        "rerun_s": seconds,
        "untouched": all(after[name] == stamp for name, stamp in before.items()),
        "all_done": len(after) == len(recordings) and all(s == "ok" for s in statuses),
        "rerun_exit": rerun.returncode,
    }


_READY = """
import time
start = time.perf_counter()
from planetias.scenarios.loader import load_scenario
from planetias.estimation import Identifier
scenario = load_scenario("paper/healthy")
built = time.perf_counter()
identifier = Identifier(scenario.parameters, scenario.simulation, scenario.encoder.ppr)
identifier.floor  # the model floor's reference simulation: part of a ready identifier
ready = time.perf_counter()
print(f"{ready - built:.3f} {ready - start:.3f}")
"""


def ready_to_fit(cache: Path) -> tuple[float, float, float]:
    """(build, build including imports, whole process) [s] of a fresh process."""
    env = {**os.environ, "PLANETIAS_CACHE_DIR": str(cache)}
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", _READY], env=env, capture_output=True,
                         text=True, check=True).stdout  # fmt: skip
    build, with_imports = (float(v) for v in out.split())
    return build, with_imports, time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=40, help="recordings (default 40)")
    parser.add_argument("--revolutions", type=float, default=4.0, help="per recording")
    parser.add_argument("--workers", type=int, default=2, help="Dask workers (default 2)")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(f"cores={os.cpu_count()} load_average_1min_at_start={load:.2f}", flush=True)
    with tempfile.TemporaryDirectory(prefix="planetias-batch-bench-") as tmp:
        root = Path(tmp)
        os.environ["PLANETIAS_CACHE_DIR"] = str(root / "cache")
        cold = ready_to_fit(root / "cache")
        warm = ready_to_fit(root / "cache")
        print(f"ready_cold_build_s={cold[0]:.2f} ready_cold_process_s={cold[2]:.2f} "
              f"ready_warm_build_s={warm[0]:.2f} ready_warm_process_s={warm[2]:.2f} "
              f"ready_warm_from_imports_s={warm[1]:.2f}", flush=True)  # fmt: skip
        (root / "recordings").mkdir()
        start = time.perf_counter()
        recordings = make_recordings(root / "recordings", args.count, args.revolutions)
        print(f"recordings={len(recordings)} revolutions={args.revolutions:g} "
              f"made_s={time.perf_counter() - start:.1f}", flush=True)  # fmt: skip
        serial_s, serial = timed_batch(recordings, root / "serial", 0)
        print(f"serial_s={serial_s:.1f}", flush=True)
        parallel_s, parallel = timed_batch(recordings, root / "parallel", args.workers)
        ratio = parallel_s / serial_s
        same = [d["identification"]["verdict"] for d in serial] == [
            d["identification"]["verdict"] for d in parallel
        ]
        failed = sum(d["status"] != "ok" for d in serial + parallel)
        right = sum(
            d["identification"]["verdict"].replace("localized fault", "sun_fault")
            == _truth(d["recording"])
            for d in parallel
        )
        print(f"parallel_s={parallel_s:.1f} workers={args.workers} parallel_over_serial="
              f"{ratio:.3f} same_verdicts={same} failed={failed} verdicts_right={right}/"
              f"{len(parallel)}", flush=True)  # fmt: skip
        resume = kill_and_rerun(recordings, root / "killed", args.workers)
        print(" ".join(f"{k}={v:.1f}" if isinstance(v, float) else f"{k}={v}"
                       for k, v in resume.items()), flush=True)  # fmt: skip
    load_end = os.getloadavg()[0]
    print(f"load_average_1min_at_end={load_end:.2f}")
    met = (
        ratio <= 0.6
        and same
        and resume["untouched"]
        and resume["all_done"]
        and resume["rerun_computed"] == args.count - resume["done_before_kill"]
        and warm[0] <= 1.0
    )
    print(f"targets_met={met}")
    return 0 if met else 1


def _truth(recording: str) -> str:
    name = Path(recording).stem.split("_", 1)[1]
    return {
        "healthy": "healthy",
        "sun_fault": "sun_fault",
        "sun_eccentricity": "eccentricity",
        "sun_fault_eccentricity": "both",
    }[name]


if __name__ == "__main__":
    sys.exit(main())
