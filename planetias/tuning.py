"""A gearbox's own model from its healthy recordings: :func:`baseline` and its result.

The recordings are read and checked as :func:`planetias.identify` reads them
(:func:`planetias.identification.prepare_identification`), then fitted together by
:class:`planetias.estimation.BaselineFitter`. The result writes the tuned scenario
(``TUNED.yaml``: the input scenario's text with the tuned values and a comment on each) and
its report (``TUNED.json``) as one set; ``identify`` against the tuned scenario names the
baseline and folds the tuned values' uncertainty into its intervals.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .inputs import load_scenario
from .readonly import frozen, thawed

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from planetias.estimation import BaselineResult
    from planetias.scenarios.loader import Scenario

__all__ = ["Baseline", "baseline", "baseline_settings"]


@dataclass(frozen=True)
class Baseline:
    """A gearbox's tuned model (:func:`baseline`).

    Attributes
    ----------
    scenario : Scenario
        The input scenario.
    result : BaselineResult
        The estimation's own result (tuned values, the ones left, the fits).
    recordings : tuple of str
        The recordings it came from.
    document : Mapping
        The report (``TUNED.json``), read-only; :meth:`to_dict` gives a copy.
    """

    scenario: Scenario = field(repr=False)
    result: BaselineResult = field(repr=False)
    recordings: tuple
    document: Mapping[str, Any] = field(repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "document", frozen(self.document))

    @property
    def tuned(self) -> dict:
        """Tuned values by name (estimate, relative_std, interval95, kind)."""
        return {v.name: v for v in self.result.tuned}

    def to_dict(self) -> dict:
        """The report ``planetias baseline`` writes (a copy)."""
        return thawed(self.document)

    def scenario_text(self, report_name: str = "TUNED.json") -> str:
        """The tuned scenario's YAML (``baseline.file`` naming ``report_name``)."""
        from planetias.scenarios.tuned_scenario import tuned_scenario_text

        return tuned_scenario_text(self.scenario, self.result, self.recordings, report_name)

    def save(self, path) -> list[Path]:
        """Write the tuned scenario to ``path`` (``.yaml``) and its report beside it
        (``.json``), atomically and together.

        Returns
        -------
        list of Path
            The files written.
        """
        from planetias.infrastructure.atomic import atomic_write_files

        path = Path(path)
        if path.suffix not in (".yaml", ".yml"):
            raise ValueError(f"path={str(path)!r} must end in .yaml or .yml (a scenario)")
        report = path.with_suffix(".json")
        text = self.scenario_text(report.name)
        files = {
            path: text.encode("utf-8"),
            report: (json.dumps(self.to_dict(), indent=1, allow_nan=False) + "\n").encode(),
        }
        atomic_write_files(files)
        return list(files)

    def plot(self, ax=None) -> Figure:
        """Each tuned value against the scenario's with its 95 % interval, and how closely
        the tuned model meets each recording: two panels."""
        from planetias.scenarios.reports.baseline_figures import baseline_figure

        return baseline_figure(self.result, ax=ax)


def baseline_settings(**settings: Any):
    """:class:`planetias.estimation.BaselineSettings` from keywords, the solver's
    ``max_iterations`` among them; TypeError naming an unknown one."""
    import dataclasses

    from planetias.estimation import BaselineSettings, SolverSettings

    names = {f.name for f in dataclasses.fields(BaselineSettings)}
    solver = {}
    if "max_iterations" in settings:
        solver["max_iterations"] = settings.pop("max_iterations")
    unknown = sorted(set(settings) - names)
    if unknown:
        raise TypeError(
            f"unknown baseline setting(s) {', '.join(unknown)}; valid: "
            f"{', '.join(sorted(names | {'max_iterations'}))}"
        )
    if "candidates" in settings and isinstance(settings["candidates"], list):
        settings["candidates"] = tuple(settings["candidates"])
    if solver:
        settings["solver"] = SolverSettings(**solver, chi_square_tolerance=1e-2)
    return BaselineSettings(**settings)


def baseline(
    recordings: Sequence,
    scenario,
    loads: Sequence[float] | None = None,
    *,
    ppr: int | None = None,
    channel: str | None = None,
    clock_hz: float | None = None,
    repair: bool = False,
    remove_line_error: bool = False,
    encoder=None,
    progress: Callable[[str, int, float], None] | None = None,
    **settings: Any,
) -> Baseline:
    """Tune ``scenario``'s gearbox to healthy ``recordings``, one operating point each.

    Parameters
    ----------
    recordings : sequence
        Paths or :class:`planetias.Recording` objects of the gearbox in a known (healthy
        or accepted) state.
    scenario : Scenario, str or path
    loads : sequence of float, optional
        Each recording's load torque [N m], as given (default: the scenario's for all).
        Two or more loads tell the gearbox apart better than one.
    ppr, channel, clock_hz, repair, remove_line_error, encoder
        As for :func:`planetias.identify`.
    progress : callable, optional
        ``progress(stage, iteration, cost)`` after every Jacobian evaluation.
    **settings
        Fields of :class:`planetias.estimation.BaselineSettings` (``candidates``,
        ``identified_std``, ``prior_std``, ...) and ``max_iterations``.

    Raises
    ------
    ValueError
        No recordings, loads that do not match them, a recording of another gear set.
    RecordingError
        A recording too short to tell the gears from the noise.
    """
    from planetias.estimation import BaselineFitter, BaselineRecord

    from .identification import prepare_identification

    chosen = baseline_settings(**settings)
    if isinstance(recordings, str | Path) or not isinstance(recordings, Sequence):
        raise TypeError(f"recordings={recordings!r} must be a sequence of recordings")
    if not recordings:
        raise ValueError("recordings=[]: a baseline needs at least one healthy recording")
    scenario = load_scenario(scenario)
    if loads is None:
        loads = [scenario.parameters.operating.load_torque] * len(recordings)
    loads = [float(v) for v in loads]
    if len(loads) != len(recordings):
        raise ValueError(f"loads={loads!r}: give {len(recordings)} loads [N m], one per recording")
    for load in loads:
        if not (math.isfinite(load) and load > 0):
            raise ValueError(f"load {load!r} N m must be a finite number > 0")
    records, names, spr = [], [], None
    for recording, load in zip(recordings, loads, strict=True):
        prepared = prepare_identification(
            recording,
            scenario,
            ppr=ppr,
            channel=channel,
            repair=repair,
            remove_line_error=remove_line_error,
            encoder=encoder,
            clock_hz=clock_hz,
        )
        if spr is not None and prepared.ppr != spr:
            raise ValueError(f"{prepared.measured.source}: ppr={prepared.ppr}, not {spr}")
        spr = prepared.ppr
        records.append(BaselineRecord(prepared.measured, load))
        names.append(str(prepared.measured.source))
    fitter = BaselineFitter(scenario.parameters, scenario.simulation, spr, chosen)
    result = fitter.fit(records, progress)
    from planetias.scenarios.reports.baseline_report import FORMAT, VERSION

    document = {
        "format": FORMAT,
        "version": VERSION,
        "scenario": scenario.name,
        "scenario_source": scenario.source,
        "overrides": list(scenario.overrides),
        "recordings": [
            {"file": n, "load_torque_Nm": load} for n, load in zip(names, loads, strict=True)
        ],
        **result.to_dict(),
    }
    return Baseline(scenario, result, tuple(names), _json_ready(document))


def _json_ready(value):
    """Floats as JSON allows them (an infinite or NaN value as None), numpy scalars as
    Python's."""
    if isinstance(value, Mapping):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
