"""One recording of a batch: the ``diagnose`` chain and, unless told not to, ``identify``.

:func:`recording_task` runs in a Dask worker (or in the calling process) and calls the public
API as the two commands do: :func:`planetias.read_recording`, :func:`planetias.diagnose` (the
pulse-train check, the paper's chain and its verdict), then the identification's two steps
(:func:`planetias.api.prepare_identification`, :func:`planetias.api.fit_prepared`). Whatever
goes wrong raises, with its one-line message; :mod:`planetias.scenarios.batch.engine` turns
that into an error row.

A worker keeps the identifiers it built (one per scenario, overrides and PPR), so the model of
a gear set is built once per worker, and its compiled integrator is loaded from the compiled
cache (:mod:`planetias.infrastructure.compiled_cache`) instead of compiled.
"""

from __future__ import annotations

from planetias.scenarios.batch.manifest import BatchItem

__all__ = ["TASK_VERSION", "recording_task", "recording_tasks"]

_IDENTIFIERS: dict = {}
_MAX_IDENTIFIERS = 8


def _identifier(scenario, item: BatchItem, ppr: int):
    from planetias.estimation import Identifier
    from planetias.identification import tuned_uncertainty

    key = (item.scenario, item.overrides, ppr)
    if key not in _IDENTIFIERS:
        if len(_IDENTIFIERS) >= _MAX_IDENTIFIERS:
            _IDENTIFIERS.pop(next(iter(_IDENTIFIERS)))
        _IDENTIFIERS[key] = Identifier(
            scenario.parameters, scenario.simulation, ppr, baseline=tuned_uncertainty(scenario)
        )
    return _IDENTIFIERS[key]


def recording_task(item: BatchItem, diagnose_only: bool = False) -> dict:
    """Diagnose (and identify) one recording.

    Parameters
    ----------
    item : BatchItem
        The recording, its scenario and overrides.
    diagnose_only : bool
        Stop after the diagnosis (no model fit).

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
    import planetias
    from planetias.api import fit_prepared, prepare_identification
    from planetias.documents import diagnosis_summary
    from planetias.scenarios.loader import load_scenario

    scenario = load_scenario(item.scenario, overrides=item.overrides)
    recording = planetias.read_recording(
        item.recording, ppr=item.ppr, channel=item.channel, clock_hz=item.clock_hz
    )
    doc = planetias.diagnose(recording, scenario).to_dict()
    out = {
        "diagnosis": {
            **diagnosis_summary(doc),
            "revolutions_used": doc["revolutions_used"],
            "caveats": [*doc["caveats"], *doc["notes"]],
        },
        "identification": None,
    }
    if diagnose_only:
        return out
    prepared = prepare_identification(recording, scenario)
    identifier = _identifier(scenario, item, prepared.ppr)
    out["identification"] = fit_prepared(prepared, identifier).to_dict()
    return out


#: Bumped when a task's result would change for the same inputs (old results are redone).
TASK_VERSION = 2


def _scenario_hash(spec: str) -> str:
    from planetias.scenarios.batch.engine import file_hash
    from planetias.scenarios.loader import resolve_scenario

    return file_hash(resolve_scenario(spec)[0])


def recording_tasks(items, diagnose_only: bool) -> list:
    """One :class:`~planetias.scenarios.batch.engine.Task` per batch item (hashes of the file and
    scenario).

    Raises
    ------
    ScenarioError
        A scenario that does not exist (before any work starts).
    """
    from pathlib import Path

    from planetias.scenarios.batch.engine import Task, file_hash, text_hash

    scenario_hashes = {spec: _scenario_hash(spec) for spec in {i.scenario for i in items}}
    tasks = []
    for item in items:
        content = file_hash(item.recording)
        digest = text_hash(
            TASK_VERSION,
            content,
            scenario_hashes[item.scenario],
            item.overrides,
            diagnose_only,
            [item.ppr, item.clock_hz, item.channel],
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
        tasks.append(Task(name, digest, recording_task, (item, diagnose_only), labels))
    return tasks
