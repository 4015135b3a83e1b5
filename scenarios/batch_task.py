"""One recording of a batch: the ``diagnose`` chain and, unless told not to, ``identify``.

:func:`recording_task` runs in a Dask worker (or in the calling process) and goes the way the
two commands go: :func:`~.commands_recording.read_for_command` and
:func:`~.commands_recording.process_pulses` (the pulse-train check), the metadata and
gear-order checks of :mod:`.recording_checks`, :func:`~.commands_diagnose.diagnose_ias` (the
paper's chain and its verdict), then :class:`~planetias.estimation.Identifier` and
:func:`~.commands_identify.summary_document` (the fit and its estimates). Whatever goes wrong
raises, with its one-line message; :mod:`.batch_engine` turns that into an error row.

A worker keeps the identifiers it built (one per scenario, overrides and PPR), so the model of
a gear set is built once per worker, and its compiled integrator is loaded from the compiled
cache (:mod:`planetias.model.compiled_cache`) instead of compiled.
"""

from __future__ import annotations

import math
import os

from .batch_manifest import BatchItem

__all__ = ["TASK_VERSION", "recording_task", "recording_tasks", "task_threads"]

_IDENTIFIERS: dict = {}
_MAX_IDENTIFIERS = 8


def task_threads(workers: int) -> int:
    """Threads each of ``workers`` workers gives an identification (the cores shared) [-]."""
    return max(1, (os.cpu_count() or 1) // max(1, int(workers)))


def _identifier(scenario, item: BatchItem, ppr: int, threads: int):
    from planetias.estimation import IdentificationSettings, Identifier

    key = (item.scenario, item.overrides, ppr, threads)
    if key not in _IDENTIFIERS:
        if len(_IDENTIFIERS) >= _MAX_IDENTIFIERS:
            _IDENTIFIERS.pop(next(iter(_IDENTIFIERS)))
        settings = IdentificationSettings(threads=threads)
        _IDENTIFIERS[key] = Identifier(scenario.parameters, scenario.simulation, ppr, settings)
    return _IDENTIFIERS[key]


def _finite(value):
    return None if value is None or not math.isfinite(value) else float(value)


def recording_task(item: BatchItem, diagnose_only: bool = False, threads: int = 1) -> dict:
    """Diagnose (and identify) one recording.

    Parameters
    ----------
    item : BatchItem
        The recording, its scenario and overrides.
    diagnose_only : bool
        Stop after the diagnosis (no model fit).
    threads : int
        Threads of the identification's mapped integrations.

    Returns
    -------
    dict
        ``diagnosis`` (verdict, reason, kurtosis, SER, TSA indicators, caveats) and
        ``identification`` (``identify``'s ``identification.json``, or None).

    Raises
    ------
    Exception
        Any failure (bad file, too few pulses, a refused or unconverged fit), one line.
    """
    import numpy as np

    from .commands_diagnose import diagnose_ias
    from .commands_identify import summary_document
    from .commands_recording import (
        minimum_pulses,
        process_pulses,
        read_for_command,
        scenario_orders,
    )
    from .jsondata import jsonable
    from .loader import load_scenario
    from .recording_checks import check_metadata, check_orders

    scenario = load_scenario(item.scenario, overrides=item.overrides)
    recording, ppr = read_for_command(item.recording, None, scenario.encoder.ppr)
    notes = check_metadata(recording, scenario)
    orders = scenario_orders(scenario)
    need, why = minimum_pulses(orders, ppr)
    processed = process_pulses(recording, ppr, min_pulses=need, min_pulses_reason=why)
    speed = np.asarray(processed.ias.speed)
    diagnosis = diagnose_ias(speed, ppr, orders, uncorrected=processed.uncorrected_speed())
    verdict, reason = diagnosis.verdict.label, diagnosis.verdict.reason
    g = scenario.gearset
    if speed.size / ppr * g.ring_teeth / g.sun_teeth >= 4.0:
        check = check_orders(speed, scenario, ppr)
        if check.consistent is False:
            verdict, reason = "inconclusive", f"the recording does not match: {check.reason}"
    a = diagnosis.analysis
    out = {
        "diagnosis": {
            "verdict": verdict,
            "reason": reason,
            "kurtosis_raw": _finite(float(a.kurtosis_raw)),
            "kurtosis_reconstructed": _finite(float(a.kurtosis_reconstructed)),
            "ser": [_finite(float(s)) for s in a.ser.values],
            "indicators": jsonable(diagnosis.indicators),
            "revolutions_used": diagnosis.n_used / ppr,
            "caveats": [*processed.warnings, *notes],
        },
        "identification": None,
    }
    if diagnose_only:
        return out
    from planetias.estimation import MeasuredIAS

    identifier = _identifier(scenario, item, ppr, threads)
    first = int(recording.metadata.get("first_pulse_line", 1))
    data = MeasuredIAS(speed, first + 1 + np.arange(speed.size), ppr, recording.source)
    result = identifier.identify(data)
    out["identification"] = jsonable(summary_document(result, recording.source, scenario.name))
    return out


#: Bumped when a task's result would change for the same inputs (old results are redone).
TASK_VERSION = 1


def _scenario_hash(spec: str) -> str:
    from .batch_engine import file_hash
    from .loader import resolve_scenario

    return file_hash(resolve_scenario(spec)[0])


def recording_tasks(items, diagnose_only: bool, workers: int) -> list:
    """One :class:`~.batch_engine.Task` per batch item (hashes of the file and scenario).

    Raises
    ------
    ScenarioError
        A scenario that does not exist (before any work starts).
    """
    from pathlib import Path

    from .batch_engine import Task, file_hash, text_hash

    threads = task_threads(workers)
    scenario_hashes = {spec: _scenario_hash(spec) for spec in {i.scenario for i in items}}
    tasks = []
    for item in items:
        content = file_hash(item.recording)
        digest = text_hash(
            TASK_VERSION, content, scenario_hashes[item.scenario], item.overrides, diagnose_only
        )
        name = f"{Path(item.recording).stem}-{text_hash(item.recording)[:8]}"
        labels = {
            "recording": item.recording,
            "gearbox": item.gearbox,
            "time": item.time,
            "scenario": item.scenario,
            "overrides": list(item.overrides),
            "content_hash": content,
        }
        tasks.append(Task(name, digest, recording_task, (item, diagnose_only, threads), labels))
    return tasks
