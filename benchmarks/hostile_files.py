"""The inputs of issue 23, each refused by a fresh ``planetias`` process: exit code and CPU.

Unlike ``benchmarks/refusals.py`` (in process, the import left out) every case here is a new
process, as a user runs it: its CPU time (user + system, of the child, from ``getrusage``)
includes the start of Python and the imports the command needs. The target: exit 2, one line
on stderr, under 2 s of CPU. Each case runs in a fresh temporary folder beside the files it
needs, under a 3 GB address-space limit (a reader that would read ``/dev/zero`` to the end
stops there instead of taking the machine's memory).

Run: ``python benchmarks/hostile_files.py`` (about a minute on two cores). The last line
holds key=value pairs for CI.
"""

from __future__ import annotations

import json
import math
import os
import resource
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import h5py
import numpy as np

from planetias.scenarios.recordings.recording_io import Recording, write_recording
from planetias.scenarios.recordings.write_formats import recording_bytes

PPR = 2500
LIMIT_S = 2.0
_MEMORY = 3 * 2**30  # [bytes] address space of each child


def _files(folder: Path) -> None:
    theta = np.arange(3 * PPR + 1) * (2 * math.pi / PPR)
    edges = 0.01 + (theta + 0.002 * np.sin(12 * theta) / 12) / 18.85
    write_recording(folder / "rec.csv", Recording(edges, ppr=PPR))
    calibration = {
        "format": "planetias encoder calibration",
        "version": 1,
        "ppr": PPR,
        "method": "no-load",
        "separated": True,
        "gear_orders": [4, 8],
        "separation_gain": 1.0,
        "residual_ratio": None,
        "line_errors_rad": [0.0] * PPR,
        "line_errors_std_rad": [0.0] * PPR,
    }
    text = json.dumps(calibration)
    (folder / "cal.json").write_text(text)
    (folder / "cal.csv").write_text(text)
    (folder / "inf.json").write_text(text.replace("[0.0, 0.0", "[1e400, 0.0", 1))
    (folder / "orders.json").write_text(text.replace("[4, 8]", "[" + "1" + "0" * 30 + "]"))
    deep = "[" * 100_000 + "]" * 100_000
    (folder / "deep.json").write_text(deep)
    lines = (folder / "rec.csv").read_text().splitlines()
    (folder / "deep.csv").write_text("\n".join([f'# metadata={{"a": {deep}}}', *lines]) + "\n")
    long = list(lines)
    long[3000] = "1" * 100_000
    (folder / "long.csv").write_text("\n".join(long) + "\n")
    (folder / "line20MB.csv").write_text("0.1\n" + "9" * 20_000_000 + "\n0.3\n")
    (folder / "zero.csv").symlink_to("/dev/zero")
    os.mkfifo(folder / "fifo.csv")
    (folder / "secret.txt").write_text("root:x:0:0:root:/root:/bin/bash\n" * 40)
    with h5py.File(folder / "external.h5", "w") as f:
        f.create_dataset(
            "pulse_times_s",
            shape=(100,),
            dtype="f8",
            external=[(str(folder / "secret.txt"), 0, 800)],
        )
    data = recording_bytes(Recording(edges, ppr=PPR), "tdms")
    (folder / "half.tdms").write_bytes(data[: len(data) // 2])
    (folder / "m_ppr.csv").write_text("recording,set\nrec.csv,encoder.ppr=-1\n")
    (folder / "m_system.csv").write_text("recording,scenario\nrec.csv,/etc/passwd\n")
    (folder / "t_bytes").mkdir()
    (folder / "t_bytes" / "results.csv").write_bytes(b"name,gearbox,time,status\n\xff\xfe,a,1,ok\n")
    (folder / "t_cell").mkdir()
    (folder / "t_cell" / "results.csv").write_text(
        "name,gearbox,time,status,tooth_stiffness_loss\nr,a,1,ok,abc\n"
    )
    name = os.fsdecode(b"rec-\xff.csv")
    shutil.copy(folder / "rec.csv", folder / name)
    (folder / "cache" / "elsewhere").mkdir(parents=True)
    (folder / "cache" / "root").mkdir()
    (folder / "cache" / "root" / "compiled").symlink_to(folder / "cache" / "elsewhere")


def _silent_server() -> tuple[str, socket.socket]:
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()

    def serve():
        connections = []
        while True:
            try:
                connections.append(server.accept()[0])  # accept, say nothing
            except OSError:
                return

    threading.Thread(target=serve, daemon=True).start()
    return f"tcp://127.0.0.1:{server.getsockname()[1]}", server


def _closed_port() -> str:
    probe = socket.socket()
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    return f"tcp://127.0.0.1:{port}"


def cases(silent: str, closed: str) -> dict[str, list[str]]:
    """Name -> ``planetias`` arguments of each case (run in the folder of :func:`_files`)."""
    map_ = ["map", "paper/healthy", "--out", "m"]
    many = ",".join(str(k) for k in range(1000))
    losses = ",".join(str(k / 1000) for k in range(1000))
    batch = ["batch", "rec.csv", "--scenario", "paper/healthy", "--out", "b", "--diagnose-only"]
    return {
        "cache clear, compiled/ linked out": ["cache", "clear"],
        "ias --encoder cal.csv --out cal.csv": [
            "ias",
            "rec.csv",
            "--encoder",
            "cal.csv",
            "--out",
            "cal.csv",
        ],
        "record, line_error_file is --out": [
            "record",
            "paper/healthy",
            "--set",
            "encoder.line_error_file=cal.json",
            "--out",
            "cal.json",
        ],
        "ias, a 100 kB line among 7500": ["ias", "long.csv", "--out", "o.npz"],
        "ias, a 20 MB line": ["ias", "line20MB.csv", "--out", "o.npz"],
        "ias, a link to /dev/zero": ["ias", "zero.csv", "--out", "o.npz"],
        "ias, a FIFO": ["ias", "fifo.csv", "--out", "o.npz"],
        "identify, a FIFO": ["identify", "fifo.csv", "--scenario", "paper/healthy"],
        "diagnose --encoder /dev/zero": [
            "diagnose",
            "rec.csv",
            "--scenario",
            "paper/healthy",
            "--encoder",
            "zero.csv",
        ],
        "record, line_error_file a FIFO": [
            "record",
            "paper/healthy",
            "--set",
            "encoder.line_error_file=fifo.csv",
            "--out",
            "r.csv",
        ],
        "ias, HDF5 external storage": ["ias", "external.h5", "--ppr", "16", "--out", "o.npz"],
        "map --offsets nan": [*map_, "--offsets", "nan"],
        "map --offsets 1e12": [*map_, "--offsets", "1e12"],
        "map --phase-deg nan": [*map_, "--phase-deg", "nan"],
        "map --offsets ''": [*map_, "--offsets="],
        "map 1000 x 1000": [*map_, "--offsets", many, "--faults", losses],
        "batch --scheduler garbage": [*batch, "--scheduler", "garbage"],
        "batch --scheduler ''": [*batch, "--scheduler", ""],
        "batch --scheduler, port refused": [*batch, "--scheduler", closed],
        "batch --scheduler, no handshake": [*batch, "--scheduler", silent],
        "batch --workers 1000000": [*batch, "--workers", "1000000"],
        "batch manifest, encoder.ppr=-1": [
            "batch",
            "--manifest",
            "m_ppr.csv",
            "--scenario",
            "paper/healthy",
            "--out",
            "b",
        ],
        "batch manifest, scenario /etc/passwd": [
            "batch",
            "--manifest",
            "m_system.csv",
            "--out",
            "b",
        ],
        "sweep --grid load=abc,def": [
            "sweep",
            "paper/healthy",
            "--grid",
            "operating.load_torque_Nm=abc,def",
            "--out",
            "s",
        ],
        "sweep --grid load=-5": [
            "sweep",
            "paper/healthy",
            "--grid",
            "operating.load_torque_Nm=-5",
            "--out",
            "s",
        ],
        "sweep --grid load=.nan": [
            "sweep",
            "paper/healthy",
            "--grid",
            "operating.load_torque_Nm=.nan",
            "--out",
            "s",
        ],
        "ias, 100k-deep metadata": ["ias", "deep.csv", "--out", "o.npz"],
        "ias --encoder 100k-deep": ["ias", "rec.csv", "--encoder", "deep.json", "--out", "o.npz"],
        "ias --encoder line error 1e400": [
            "ias",
            "rec.csv",
            "--encoder",
            "inf.json",
            "--out",
            "o.npz",
        ],
        "ias --encoder gear order 1e30": [
            "ias",
            "rec.csv",
            "--encoder",
            "orders.json",
            "--out",
            "o.npz",
        ],
        "trend, results.csv not UTF-8": ["trend", "t_bytes"],
        "trend, a cell not a number": ["trend", "t_cell"],
        "ias, a name not UTF-8": ["ias", os.fsdecode(b"rec-\xff.csv"), "--out", "o.npz"],
        "ias, a TDMS cut in half": ["ias", "half.tdms", "--out", "o.npz"],
    }


def _limit() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (_MEMORY, _MEMORY))


def run(argv: list[str], folder: Path) -> tuple[int, float, str]:
    """Exit code, CPU of the child [s] and its stderr."""
    env = {**os.environ, "PLANETIAS_CACHE_DIR": str(folder / "cache" / "root")}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(
        [sys.executable, "-m", "planetias.cli", *argv],
        cwd=folder,
        env=env,
        capture_output=True,
        timeout=60,
        preexec_fn=_limit,
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return done.returncode, cpu, done.stderr.decode("utf-8", "replace")


def main() -> int:
    silent, server = _silent_server()
    worst, failures = 0.0, []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        _files(folder)
        for name, argv in cases(silent, _closed_port()).items():
            start = time.monotonic()
            code, cpu, err = run(argv, folder)
            wall = time.monotonic() - start
            lines = [line for line in err.splitlines() if line.strip()]
            ok = code == 2 and len(lines) == 1 and cpu < LIMIT_S
            worst = max(worst, cpu)
            if not ok:
                failures.append(name)
            shown = lines[-1][:110] if lines else ""
            print(f"{name:38s} exit {code:3d}  {cpu:5.2f} s CPU {wall:5.2f} s wall  {shown}")
    server.close()
    print(f"cases={len(cases('', ''))} failures={len(failures)} worst_cpu_s={worst:.2f}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
