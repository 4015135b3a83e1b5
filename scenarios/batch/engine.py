"""Run many independent tasks on Dask, keep each result as it ends, and skip what is done.

A batch (``planetias batch``) or a sweep (``planetias sweep``) is a list of :class:`Task`, each
one call of a module-level function (picklable, so that it runs in a worker process). The
engine submits them to a ``dask.distributed`` cluster (a ``LocalCluster`` of worker processes,
one thread each, or the scheduler at an address), and as each task ends, in the order they
end:

* its result document goes to ``OUT/results/<name>.json`` (atomically: written to a temporary
  file in the folder and moved over the old one),
* ``OUT/results.csv`` and ``OUT/results.parquet`` are rewritten with every result so far
  (:mod:`.table`),
* a line on stderr says how many are done, how many failed, and the time left.

So a crash or a kill loses only the tasks then running. A rerun reads the result documents
first and submits only the tasks whose document is missing, was left by a worker that died,
or carries another ``task_hash`` (the hash of everything the result depends on: the
recording's content, the scenario's, the overrides, the options). A task that raises becomes
an error document with the first line of its message (``status: error``); the batch goes on.
Such an error is kept on a rerun (the same input fails the same way): delete its document to
try again.

``workers=0`` runs the tasks one after another in this process, without Dask (the serial
baseline of ``benchmarks/batch.py``).

An interrupted task is never a result. Ctrl-C (or SIGTERM) while a task runs in this process
can come back from CasADi's integrator as a ``RuntimeError`` ("CV_RHSFUNC_FAIL"); the engine
watches for the signal while it runs tasks and re-raises it instead of storing an error row,
so the batch stops at once and a rerun does the task again. Local worker processes are started
with SIGINT ignored: Ctrl-C stops the batch, which closes the cluster, and no worker turns it
into a failed task. Folders are made when the first result is written: a run that fails before
leaves no empty ``results/``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

__all__ = ["FLEET_HINT", "Task", "file_hash", "missing_fleet", "run_tasks", "text_hash"]

#: What to install for batch runs (dask.distributed and pyarrow).
FLEET_HINT = "pip install 'planetias[fleet]' (dask[distributed] and pyarrow)"


def missing_fleet(need_dask: bool = True) -> list[str]:
    """The fleet extra's modules that are not installed (empty when all are there); found,
    not imported (distributed takes a second of CPU to import)."""
    import importlib.util

    missing = []
    for name in ["pyarrow", *(("dask", "distributed") if need_dask else ())]:
        try:
            found = importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            missing.append(name)
    return missing


def file_hash(path: str | Path) -> str:
    """SHA-256 of a file's bytes [hex]."""
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def text_hash(*parts: Any) -> str:
    """SHA-256 of the JSON of ``parts`` [hex]."""
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()


@dataclass(frozen=True)
class Task:
    """One unit of work.

    Attributes
    ----------
    name : str
        Unique within the batch; the result document is ``results/<name>.json``.
    task_hash : str
        Hash of everything the result depends on (a matching document is not redone).
    function : callable
        A module-level function, ``function(*args) -> dict``.
    args : tuple
        Its arguments (picklable).
    labels : dict
        Copied into the result document (and refreshed on a rerun): where it came from.
    """

    name: str
    task_hash: str
    function: Callable[..., dict]
    args: tuple = ()
    labels: dict = field(default_factory=dict)


def _one_line(error: BaseException) -> str:
    text = str(error).strip().splitlines()
    return text[0] if text else type(error).__name__


#: Signals received while tasks run in this process (:func:`_watching_signals`).
_RECEIVED: list[int] = []


@contextlib.contextmanager
def _watching_signals():
    """Note SIGINT and SIGTERM while the block runs, then let the previous handlers act (the
    command line's raise KeyboardInterrupt or SystemExit)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}

    def noted(signum, frame):
        _RECEIVED.append(signum)
        handler = previous.get(signum)
        if callable(handler):
            handler(signum, frame)
        elif signum == signal.SIGINT:
            raise KeyboardInterrupt
        else:
            raise SystemExit(128 + signum)

    for signum in (signal.SIGINT, signal.SIGTERM):
        previous[signum] = signal.signal(signum, noted)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        _RECEIVED.clear()


@contextlib.contextmanager
def _children_ignore_sigint():
    """Processes started in the block inherit SIGINT ignored (a Dask worker then never turns
    Ctrl-C into a failed task; the batch itself stops and closes them)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _guarded(function, args) -> dict:
    """Run ``function(*args)``: its result, or an error document, and the time taken.

    Raises
    ------
    KeyboardInterrupt
        A task that failed because a signal arrived (in this process) is not a result.
    """
    start = time.perf_counter()
    try:
        out = {"status": "ok", "error": None, **function(*args)}
    except Exception as error:  # a failing task is a row, never the batch's end
        if _RECEIVED:  # "the integrator failed" after Ctrl-C: the interrupt, not a result
            raise KeyboardInterrupt from error
        out = {"status": "error", "error": _one_line(error)}
    out["seconds"] = time.perf_counter() - start
    return out


def _document(task: Task, out: dict) -> dict:
    return {"name": task.name, **task.labels, "task_hash": task.task_hash, **out}


def _previous(path: Path, task: Task) -> dict | None:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if doc.get("task_hash") != task.task_hash or doc.get("transient"):
        return None
    return {**doc, **task.labels}


def _clock(seconds: float) -> str:
    minutes, secs = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


class _Ledger:
    """The results so far, written out as each task ends, and the progress line."""

    def __init__(self, tasks, folder: Path, parquet: bool, stream, quiet: bool, label: str, row):
        self.tasks = tasks
        self.row = row
        self.folder = folder
        self.parquet = parquet
        self.stream = stream
        self.quiet = quiet
        self.label = label
        self.docs: dict[str, dict] = {}
        self.start = time.monotonic()
        self.computed = 0
        self.to_compute = 0

    def keep(self, doc: dict) -> None:
        """Store a finished task's document, rewrite the tables, say so."""
        from ...infrastructure.atomic import atomic_write_json
        from ..jsondata import jsonable

        doc = jsonable(doc)
        self.docs[doc["name"]] = doc
        (self.folder / "results").mkdir(parents=True, exist_ok=True)
        atomic_write_json(self.folder / "results" / f"{doc['name']}.json", doc)
        self.computed += 1
        self.write_tables()
        self.say(doc)

    def write_tables(self) -> None:
        from .table import COLUMNS, row_from_document, write_tables

        row, columns = self.row or (row_from_document, COLUMNS)
        rows = [row(self.docs[t.name]) for t in self.tasks if t.name in self.docs]
        write_tables(rows, self.folder, parquet=self.parquet, columns=columns)

    def say(self, doc: dict | None = None) -> None:
        if self.quiet:
            return
        done = len(self.docs)
        failed = sum(d["status"] != "ok" for d in self.docs.values())
        elapsed = time.monotonic() - self.start
        left = self.to_compute - self.computed
        eta = f", ~{_clock(elapsed / self.computed * left)} left" if self.computed else ""
        last = ""
        if doc is not None:
            last = f" ({doc['name']}: {doc['status'] if doc['error'] is None else doc['error']})"
        self.stream.write(
            f"{self.label}: {done}/{len(self.tasks)} done, {failed} failed{eta}{last}\n"
        )
        self.stream.flush()


def _client(workers: int, scheduler: str | None, processes: bool):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler, timeout="20s"), None
    with _children_ignore_sigint():
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=processes,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        )
    return Client(cluster), cluster


def run_tasks(
    tasks: list[Task],
    folder: str | Path,
    *,
    workers: int = 2,
    scheduler: str | None = None,
    processes: bool = True,
    parquet: bool = True,
    quiet: bool = False,
    stream: TextIO | None = None,
    label: str = "batch",
    table: tuple | None = None,
) -> list[dict]:
    """Run ``tasks`` (those not done yet), keeping each result as it ends.

    Parameters
    ----------
    tasks : list of Task
        Unique names.
    folder : path
        ``OUT``: ``results/``, ``results.csv``, ``results.parquet`` go there.
    workers : int
        Worker processes of the local cluster; 0 runs in this process, without Dask.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); its workers must see the
        same files at the same paths.
    processes : bool
        Local workers as processes (threads otherwise: for tests).
    parquet : bool
        Also write ``results.parquet``.
    quiet : bool
        No progress lines on ``stream`` (default stderr).
    label : str
        What the progress lines call the run.
    table : (callable, dict), optional
        ``(row_from_document, columns)`` of the results table (default: the batch's,
        :mod:`.table`).

    Returns
    -------
    list of dict
        Every task's result document, in the order of ``tasks``.
    """
    names = [t.name for t in tasks]
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"tasks named twice: {', '.join(twice)}")
    folder = Path(folder)
    stream = sys.stderr if stream is None else stream
    ledger = _Ledger(tasks, folder, parquet, stream, quiet, label, table)
    pending = []
    for task in tasks:
        previous = _previous(folder / "results" / f"{task.name}.json", task)
        if previous is None:
            pending.append(task)
        else:
            ledger.docs[task.name] = previous
    ledger.to_compute = len(pending)
    if ledger.docs:
        folder.mkdir(parents=True, exist_ok=True)
        ledger.write_tables()
        if not quiet:
            ledger.stream.write(f"{label}: {len(ledger.docs)} already done, skipped\n")
    if not pending:
        ledger.say()
        return [ledger.docs[n] for n in names]
    if workers == 0 and not scheduler:
        with _watching_signals():
            for task in pending:
                ledger.keep(_document(task, _guarded(task.function, task.args)))
        return [ledger.docs[n] for n in names]
    _run_on_dask(pending, ledger, workers, scheduler, processes)
    return [ledger.docs[n] for n in names]


def _run_on_dask(pending, ledger: _Ledger, workers, scheduler, processes) -> None:
    from dask.distributed import as_completed

    client, cluster = _client(workers, scheduler, processes)
    futures: dict = {}
    try:
        futures = {
            client.submit(_guarded, t.function, t.args, key=f"{t.name}-{t.task_hash[:12]}"): t
            for t in pending
        }
        with _watching_signals():
            for future in as_completed(futures):
                task = futures[future]
                try:
                    out = future.result()
                except Exception as error:  # the worker died or was lost: redone on a rerun
                    if _RECEIVED:
                        raise KeyboardInterrupt from error
                    out = {"status": "error", "error": _one_line(error), "transient": True}
                if _RECEIVED:  # a task that failed with the interrupt is no result
                    raise KeyboardInterrupt
                ledger.keep(_document(task, out))
    except BaseException:
        wait = 1  # interrupted: the local workers are killed, not waited for
        with contextlib.suppress(Exception):
            client.cancel(list(futures), force=True)  # a remote scheduler stops them too
        raise
    else:
        wait = 5
    finally:
        if cluster is not None and wait < 5:
            _stop_local_workers(cluster)
        with contextlib.suppress(Exception):
            client.close(timeout=wait)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=wait)


def _stop_local_workers(cluster) -> None:
    """After an interrupt, kill the local cluster's worker processes: one busy in an
    integration (C code) cannot answer a polite close, which Dask waits 5 s for, twice (at
    the close and again at exit). Their nannies are told first that they are closing, so
    that they do not start new workers in place of the killed ones. Only the processes of
    this cluster's nannies are killed."""
    import os

    from distributed.core import Status

    pids = []
    for nanny in list(getattr(cluster, "workers", {}).values()):
        process = getattr(getattr(nanny, "process", None), "process", None)
        if process is None:  # a thread worker, or one not started
            continue
        nanny.status = Status.closing_gracefully
        with contextlib.suppress(Exception):
            pids.append(int(process.pid))
    for pid in pids:
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)
    deadline = time.monotonic() + 2.0
    for pid in pids:  # reaped by multiprocessing; wait until each is gone
        while time.monotonic() < deadline:
            try:
                os.kill(pid, 0)
            except OSError:
                break
            time.sleep(0.02)
