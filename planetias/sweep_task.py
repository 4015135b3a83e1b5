"""One point of a sweep: ``record`` and ``diagnose`` of the scenario at that point.

:func:`point_task` records the scenario with the point's overrides as ``planetias record``
does (:func:`planetias.record`: the encoder's artefacts seeded) and runs the pulse-train check,
the paper's chain and its verdict on it (:func:`planetias.diagnose`). The table
(:data:`SWEEP_COLUMNS`) holds the point's values, the simulated condition, the verdict,
kurtosis, SER and the TSA indicators. The tasks run on
:mod:`planetias.scenarios.batch.engine`, resumable like a batch.
"""

from __future__ import annotations

import math

__all__ = ["SWEEP_COLUMNS", "point_task", "sweep_row", "sweep_tasks"]

#: Bumped when a point's result would change for the same inputs (old results are redone).
TASK_VERSION = 1

_INDICATORS = ("fm0", "fm4", "na4", "m6a", "m8a")

#: The sweep table's fixed columns and their Arrow types (the grid's keys come first).
SWEEP_COLUMNS = {
    "name": "string",
    "status": "string",
    "condition": "string",
    "verdict": "string",
    "kurtosis_raw": "float64",
    "kurtosis_reconstructed": "float64",
    "ser_1": "float64",
    "ser_2": "float64",
    "ser_3": "float64",
    **{name: "float64" for name in _INDICATORS},
    "seconds": "float64",
    "error": "string",
}


def _finite(value):
    if value is None or isinstance(value, str):
        return None
    return float(value) if math.isfinite(value) else None


def point_task(scenario_spec: str, overrides: tuple[str, ...], seed: int | None) -> dict:
    """Simulate and diagnose the scenario at one point.

    Returns
    -------
    dict
        ``condition`` (the simulated one's label) and ``diagnosis`` (verdict, reason,
        kurtosis, SER, indicators).
    """
    import planetias
    from planetias.documents import diagnosis_summary

    scenario = planetias.load_scenario(scenario_spec, overrides)
    recording = planetias.record(scenario, seed)
    doc = planetias.diagnose(recording, scenario).to_dict()
    return {
        "condition": scenario.parameters.condition.label,
        "diagnosis": diagnosis_summary(doc),
    }


def sweep_row(doc: dict) -> dict:
    """One table row of a point's result document (the grid's values under their keys)."""
    diagnosis = doc.get("diagnosis") or {}
    ser = list(diagnosis.get("ser") or ()) + [None] * 3
    indicators = diagnosis.get("indicators") or {}
    row = dict(doc.get("grid") or {})
    row.update(
        name=doc.get("name"),
        status=doc.get("status"),
        condition=doc.get("condition"),
        verdict=diagnosis.get("verdict"),
        kurtosis_raw=_finite(diagnosis.get("kurtosis_raw")),
        kurtosis_reconstructed=_finite(diagnosis.get("kurtosis_reconstructed")),
        ser_1=_finite(ser[0]),
        ser_2=_finite(ser[1]),
        ser_3=_finite(ser[2]),
        seconds=_finite(doc.get("seconds")),
        error=doc.get("error"),
        **{k: _finite(indicators.get(k)) for k in _INDICATORS},
    )
    return row


def sweep_tasks(scenario_spec: str, overrides, points, seed: int | None) -> tuple[list, dict]:
    """The tasks of a sweep and the table's columns (the grid's keys, then the fixed ones)."""
    from planetias.scenarios.batch.engine import Task, file_hash, text_hash
    from planetias.scenarios.batch.sweep_grid import point_name
    from planetias.scenarios.loader import resolve_scenario

    scenario_hash = file_hash(resolve_scenario(scenario_spec)[0])
    keys = [p.partition("=")[0] for p in points[0]] if points else []
    tasks = []
    for index, point in enumerate(points):
        every = (*overrides, *point)
        digest = text_hash(TASK_VERSION, scenario_hash, every, seed)
        grid = {p.partition("=")[0]: p.partition("=")[2] for p in point}
        labels = {"scenario": scenario_spec, "overrides": list(every), "grid": grid}
        tasks.append(
            Task(point_name(index, point), digest, point_task, (scenario_spec, every, seed), labels)
        )
    return tasks, {**dict.fromkeys(keys, "string"), **SWEEP_COLUMNS}
