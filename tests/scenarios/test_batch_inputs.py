"""``planetias batch`` before and around the work (issue 23): every row, address and worker
count checked before a cluster is touched, and an interrupted task never stored as a result."""

from __future__ import annotations

import json
import math
import signal
import socket
import threading
import time

import numpy as np
import pytest

from planetias import batch_task
from planetias.cli import main
from planetias.scenarios.batch.cluster_options import check_scheduler, check_workers
from planetias.scenarios.recordings.recording_io import Recording, write_recording

PPR = 2500


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    theta = np.arange(2 * PPR + 1) * (2 * math.pi / PPR)
    for name in ("a", "b", "c"):
        write_recording(tmp_path / f"{name}.csv", Recording(0.01 + theta / 18.85, ppr=PPR))
    return tmp_path


def refused(capsys, *argv, expect):
    start = time.process_time()
    code = main([str(a) for a in argv])
    cpu = time.process_time() - start
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and expect in err, err
    assert cpu < 2.0, cpu
    return err


@pytest.mark.parametrize(
    ("row", "expect"),
    [
        ("a.csv,paper/healthy,encoder.ppr=-1", "row 3: paper/healthy.yaml: encoder.ppr = -1"),
        ("a.csv,/etc/passwd,", "row 3: /etc/passwd"),
        ("a.csv,paper/healthy,operating.load_torque_Nm=abc", "operating.load_torque_Nm = 'abc'"),
    ],
)
def test_every_manifest_row_is_checked_before_any_work(folder, capsys, monkeypatch, row, expect):
    ran = []
    monkeypatch.setattr(batch_task, "recording_task", lambda *a: ran.append(a) or {})
    (folder / "m.csv").write_text(f"recording,scenario,set\nb.csv,paper/healthy,\n{row}\n")
    before = sorted(p.name for p in folder.iterdir())
    refused(capsys, "batch", "--manifest", "m.csv", "--out", "out", "--workers", 0, expect=expect)
    assert ran == [] and sorted(p.name for p in folder.iterdir()) == before


def test_recordings_that_are_not_files_are_refused_before_any_work(folder, capsys):
    import os

    os.mkfifo(folder / "fifo.csv")
    (folder / "m.csv").write_text("recording\nfifo.csv\n")
    refused(capsys, "batch", "fifo.csv", "--scenario", "paper/healthy", "--out", "o", expect="FIFO")
    refused(capsys, "batch", "--manifest", "m.csv", "--scenario", "paper/healthy", "--out", "o",
            expect="row 2, column 1 (recording): is a FIFO")  # fmt: skip


def test_worker_counts_are_checked():
    assert check_workers(0) == 0 and check_workers(2) == 2
    with pytest.raises(ValueError, match="--workers 1000000: more than the"):
        check_workers(1_000_000)
    with pytest.raises(ValueError, match="must be a whole number"):
        check_workers(-1)


@pytest.fixture
def listener():
    """A local TCP server that answers every connection with ``banner`` (None: says nothing)."""
    servers = []

    def start(banner):
        server = socket.socket()
        server.bind(("127.0.0.1", 0))
        server.listen()
        servers.append(server)

        def serve():
            while True:
                try:
                    connection, _ = server.accept()
                except OSError:
                    return
                if banner is not None:
                    connection.sendall(banner)
                threading.Timer(3.0, connection.close).start()

        threading.Thread(target=serve, daemon=True).start()
        return f"tcp://127.0.0.1:{server.getsockname()[1]}"

    yield start
    for server in servers:
        server.close()


def test_scheduler_addresses_are_checked_before_the_cluster_is_touched(folder, capsys, listener):
    closed = socket.socket()
    closed.bind(("127.0.0.1", 0))
    port = closed.getsockname()[1]
    closed.close()  # nothing listens there now
    cases = [
        ("garbage", "expected tcp://HOST:PORT"),
        ("", "give the scheduler's address"),
        ("inproc://x", "protocol 'inproc' is not one of"),
        (f"tcp://127.0.0.1:{port}", "cannot connect (Connection refused)"),
        (listener(b"SSH-2.0-OpenSSH_9.6\r\n"), "is not a Dask handshake"),
        (listener(None), "sent no Dask handshake within 2 s"),
    ]
    for address, expect in cases:
        start = time.monotonic()
        refused(capsys, "batch", "a.csv", "--scenario", "paper/healthy", "--out", "out",
                "--scheduler", address, expect=expect)  # fmt: skip
        assert time.monotonic() - start < 5.0, address
    assert not (folder / "out").exists()


def test_a_real_scheduler_passes_the_check():
    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=0, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=":0"
    ) as cluster:
        assert check_scheduler(cluster.scheduler_address) == cluster.scheduler_address
        assert check_scheduler(cluster.scheduler_address.removeprefix("tcp://"))


def test_an_interrupted_task_is_not_a_result_and_the_batch_stops_at_once(
    folder, capsys, monkeypatch
):
    """Ctrl-C inside CasADi's integrator comes back as a RuntimeError (CV_RHSFUNC_FAIL)."""
    ran = []

    def task(item, diagnose_only=False):
        ran.append(item.recording)
        if item.recording.endswith("a.csv"):
            raise ValueError("a.csv: holds too few pulses")  # a real failure: a row
        try:
            signal.raise_signal(signal.SIGINT)  # Ctrl-C, taken by the integrator...
        except KeyboardInterrupt:
            raise RuntimeError(
                "Error in Function::call for 'F' [CVODES]: CV_RHSFUNC_FAIL"
            ) from None
        return {"diagnosis": {"verdict": "healthy"}, "identification": None}

    monkeypatch.setattr(batch_task, "recording_task", task)
    argv = ["batch", "a.csv", "b.csv", "c.csv", "--scenario", "paper/healthy", "--out", "out",
            "--workers", "0", "-q"]  # fmt: skip
    start = time.monotonic()
    assert main(argv) == 130
    assert time.monotonic() - start < 5.0
    assert "interrupted" in capsys.readouterr().err
    assert [r.rsplit("/", 1)[1] for r in ran] == ["a.csv", "b.csv"]  # c.csv never started
    stored = {json.loads(p.read_text())["recording"].rsplit("/", 1)[1]: json.loads(p.read_text())
              for p in (folder / "out" / "results").iterdir()}  # fmt: skip
    assert sorted(stored) == ["a.csv"] and stored["a.csv"]["status"] == "error"

    def finished(item, diagnose_only=False):
        ran.append(item.recording)
        return {"diagnosis": {"verdict": "healthy"}, "identification": None}

    monkeypatch.setattr(batch_task, "recording_task", finished)
    ran.clear()
    assert main(argv) == 1  # a.csv's failure stands; b.csv and c.csv are done now
    assert sorted(r.rsplit("/", 1)[1] for r in ran) == ["b.csv", "c.csv"]


def test_a_run_that_fails_before_any_result_leaves_no_folder(folder, monkeypatch, capsys):
    from planetias.scenarios.batch import engine as batch_engine

    def broken(*args, **kwargs):
        raise OSError("the cluster would not start")

    monkeypatch.setattr(batch_engine, "_client", broken)
    argv = ["batch", "a.csv", "--scenario", "paper/healthy", "--out", "out/deep", "--workers", "1"]
    assert main(argv) == 1
    assert "the cluster would not start" in capsys.readouterr().err
    assert not (folder / "out").exists()


@pytest.mark.slow
def test_ctrl_c_on_local_workers_exits_at_once_and_records_no_interrupted_task(folder):
    """SIGINT to the process group, as a terminal sends it, while a worker process is in the
    middle of an identification (C code that no polite close interrupts)."""
    import os
    import subprocess
    import sys

    theta = np.arange(3 * PPR + 1) * (2 * math.pi / PPR)
    ripple = 0.01 + (theta + 0.002 * np.sin(12 * theta) / 12) / 18.85  # an identification: ~20 s
    for name in ("a", "b", "c"):
        write_recording(folder / f"{name}.csv", Recording(ripple, ppr=PPR))
    argv = [sys.executable, "-m", "planetias.cli", "batch", "a.csv", "b.csv", "c.csv",
            "--scenario", "paper/healthy", "--out", "out", "--workers", "1", "-q"]  # fmt: skip
    child = subprocess.Popen(argv, cwd=folder, start_new_session=True, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not (folder / "out" / "results").exists():
            time.sleep(0.2)  # the first identification done: the second one is running
        time.sleep(3.0)
        start = time.monotonic()
        os.killpg(child.pid, signal.SIGINT)
        code = child.wait(timeout=30)
        took = time.monotonic() - start
    finally:
        if child.poll() is None:
            os.killpg(child.pid, signal.SIGKILL)
    err = child.stderr.read().decode()
    child.stderr.close()
    assert code == 130 and "interrupted" in err, err
    assert took < 5.0, took
    docs = [json.loads(p.read_text()) for p in (folder / "out" / "results").iterdir()]
    assert 1 <= len(docs) < 3  # the first done, the one running when interrupted not stored
    assert not any("RHSFUNC" in (d["error"] or "") or d.get("transient") for d in docs)
    gone = time.monotonic() + 5.0  # no worker of the group is left (the tracker ends last)
    while time.monotonic() < gone:
        try:
            os.killpg(child.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    with pytest.raises(ProcessLookupError):
        os.killpg(child.pid, 0)
