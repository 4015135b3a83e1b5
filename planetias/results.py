"""What the public API returns: results with ``.to_dict()`` and ``.plot()``.

Every result holds the rooms' own objects (a ``Solution``, a ``PulseRecording``, the
estimation's ``IdentificationResult``, ...) and adds two things: ``to_dict()``, a fresh copy
of the plain-JSON document the command line's ``--json`` prints, and ``plot(ax=None)``, a
:class:`matplotlib.figure.Figure` drawn by the figure modules of :mod:`planetias.scenarios`
(matplotlib is imported only then, and no backend is selected: a notebook shows the figure, a
script saves it). ``ax`` may be None (a new figure), a Figure (new panels on it), an Axes
(one-panel results) or a sequence of axes (one per panel). The results are frozen, and what
they hold is read-only (documents as read-only mappings, arrays as read-only views).

The names here are the ones users hold (``planetias.Recording``, ``planetias.Identification``);
the rooms' classes they wrap have their own names (``PulseRecording``,
``IdentificationResult``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .readonly import frozen, readonly_array, thawed

if TYPE_CHECKING:  # the rooms' classes, for the annotations only (no import at run time)
    from matplotlib.figure import Figure

    from planetias.diagnostics.carrier_diagnosis import CarrierDiagnosis
    from planetias.estimation import IdentificationResult
    from planetias.model.orders import CharacteristicOrders
    from planetias.model.solution import Solution
    from planetias.scenarios.loader import Scenario
    from planetias.scenarios.pulses.pulse_pipeline import ProcessedPulses
    from planetias.scenarios.recordings.recorder import RecordedScenario
    from planetias.scenarios.recordings.recording import PulseRecording
    from planetias.scenarios.reports.simulation_report import SimulationRun
    from planetias.scenarios.reports.torque_balance_comparison import VariantResult

__all__ = [
    "Comparison",
    "Diagnosis",
    "Identification",
    "MeshStiffness",
    "Recording",
    "Simulation",
]


def _axes_figure(ax) -> tuple[Figure, Any]:
    """The figure and the axes of a one-panel plot: a new figure, ``ax``'s, or a new panel
    on a given Figure (:func:`planetias.scenarios.reports.figure_io.panels`)."""
    from planetias.scenarios.reports.figure_io import panels

    figure, (axes,) = panels(ax, 1, 9.0, 3.4)
    return figure, axes


def _legend_above(ax, entries: int) -> None:
    """The legend above the axes, right-aligned, off the data (the title goes left)."""
    ax.legend(
        loc="lower right",
        bbox_to_anchor=(1.0, 1.0),
        ncols=max(1, min(entries, 4)),
        fontsize="small",
        frameon=False,
    )


def _set(instance, **values) -> None:
    for name, value in values.items():
        object.__setattr__(instance, name, value)


@dataclass(frozen=True)
class Simulation:
    """A simulated record of a scenario (:func:`planetias.simulate`).

    Attributes
    ----------
    scenario : Scenario
        What was simulated.
    solution : Solution
        Every body's angle and speed on the carrier-angle grid, the mesh forces
        (:class:`planetias.model.solution.Solution`).
    run : SimulationRun
        The model and simulator behind it (reusable for more runs).
    """

    scenario: Scenario
    solution: Solution
    run: SimulationRun = field(repr=False)

    def to_dict(self) -> dict:
        """``summary.json`` of ``planetias run``: speeds, static balance, kurtosis, SER."""
        from planetias.scenarios.reports.simulation_report import summary

        return thawed(summary(self.run))

    def plot(self, ax=None, revolutions: float = 5.0) -> Figure:
        """The carrier IAS fluctuation over ``revolutions`` carrier turns (like Fig. 9);
        ``ax``: None, a Figure or an Axes."""
        from planetias.scenarios.reports.simulation_report import carrier_ias_figure

        figure, axes = _axes_figure(ax)
        carrier_ias_figure(self.run, revolutions, ax=axes)
        return figure


@dataclass(frozen=True)
class Recording:
    """An encoder recording (:func:`planetias.record`, :func:`planetias.read_recording`).

    Attributes
    ----------
    data : PulseRecording
        Edge times, counter ticks, PPR and metadata as read or simulated
        (:class:`planetias.scenarios.recordings.recording.PulseRecording`).
    truth : Mapping or None
        What was simulated (``FILE.truth.json``), for a simulated recording (read-only).
    recorded : RecordedScenario or None
        The simulation behind a simulated recording (its sampled channels, if any).
    """

    data: PulseRecording
    truth: Mapping[str, Any] | None = None
    recorded: RecordedScenario | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        _set(self, truth=None if self.truth is None else frozen(self.truth))

    @property
    def pulse_times(self) -> np.ndarray:
        """Rising-edge times [s] (read-only)."""
        return readonly_array(self.data.pulse_times)

    @property
    def ppr(self) -> int | None:
        """Pulses per revolution, when known."""
        return self.data.ppr

    @property
    def source(self) -> str:
        """Where the recording came from."""
        return self.data.source

    def save(self, path, fmt: str | None = None) -> list[Path]:
        """Write the recording (format from ``fmt`` or the suffix) and, for a simulated one,
        ``PATH.truth.json`` beside it; both atomically, together.

        Returns
        -------
        list of Path
            The files written.
        """
        import json

        from planetias.infrastructure.atomic import atomic_write_files
        from planetias.scenarios.recordings.recording_io import format_of, recording_bytes
        from planetias.scenarios.recordings.write_formats import FORMAT_NAMES

        path = Path(path)
        fmt = FORMAT_NAMES.get(fmt, fmt) if fmt else format_of(path)
        sampled = None if self.recorded is None else self.recorded.sampled
        files = {path: recording_bytes(self.data, fmt, sampled)}
        if self.recorded is not None:
            truth = self.recorded.truth(path, fmt)
            text = json.dumps(truth, indent=2, allow_nan=False) + "\n"
            files[path.with_name(f"{path.name}.truth.json")] = text.encode("utf-8")
        atomic_write_files(files)
        return list(files)

    def to_dict(self) -> dict:
        """Source, pulses, PPR, counter clock, metadata and the truth (if simulated): a copy."""
        from planetias.scenarios.jsondata import jsonable

        return jsonable(
            {
                "source": self.source,
                "pulses": self.data.n_pulses,
                "ppr": self.ppr,
                "clock_hz": self.data.clock_frequency,
                "metadata": thawed(self.data.metadata),
                "truth": thawed(self.truth),
            }
        )

    def plot(self, ax=None) -> Figure:
        """The carrier IAS of the raw pulse train (elapsed-time method) against its angle;
        ``ax``: None, a Figure or an Axes."""
        from planetias.diagnostics import ias_from_pulse_times

        if self.ppr is None:
            raise ValueError(f"{self.source}: the recording does not say its ppr: plot needs it")
        figure, ax = _axes_figure(ax)
        ias = ias_from_pulse_times(self.pulse_times, self.ppr)
        ax.plot(ias.angle, ias.speed, lw=0.6)
        ax.set_xlabel("carrier angle [rad]")
        ax.set_ylabel("carrier IAS [rad/s]")
        ax.set_title(f"{self.source}: {self.data.n_pulses} pulses at ppr={self.ppr}", loc="left")
        ax.set_xlim(0, float(np.max(ias.angle)))
        return figure


@dataclass(frozen=True)
class Diagnosis:
    """The paper's chain and a verdict on one recording (:func:`planetias.diagnose`).

    Attributes
    ----------
    verdict : str
        ``healthy``, ``localized fault``, ``eccentricity``, ``both`` or ``inconclusive``.
    document : Mapping
        The full report (``summary.json`` of ``planetias diagnose``), read-only;
        :meth:`to_dict` gives a copy.
    carrier : CarrierDiagnosis
        Spectra, reconstruction, kurtosis, SER, TSA indicators and the verdict's evidence.
    angle, speed : ndarray
        The analysed carrier IAS [rad, rad/s] (read-only).
    orders : CharacteristicOrders
        The gear set's orders.
    processed : ProcessedPulses or None
        The pulse train behind it (None when IAS was given).
    """

    verdict: str
    document: Mapping[str, Any]
    carrier: CarrierDiagnosis = field(repr=False)
    angle: np.ndarray = field(repr=False)
    speed: np.ndarray = field(repr=False)
    orders: CharacteristicOrders = field(repr=False)
    processed: ProcessedPulses | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        _set(
            self,
            document=frozen(self.document),
            angle=readonly_array(self.angle),
            speed=readonly_array(self.speed),
        )

    def to_dict(self) -> dict:
        """The report ``planetias diagnose --json`` prints (a copy)."""
        return thawed(self.document)

    def plot(self, ax=None, revolutions: float = 5.0) -> Figure:
        """The reconstructed abnormal signal over the IAS (like Fig. 12), verdict in the title;
        ``ax``: None, a Figure or an Axes."""
        figure, ax = _axes_figure(ax)
        n = self.carrier.n_used
        spr = round(2 * np.pi / (self.angle[1] - self.angle[0]))
        count = max(2, min(n, round(revolutions * spr)))
        mean = float(self.speed[:n].mean())
        ax.plot(self.angle[:count], self.speed[:count] - mean, lw=0.5, color="0.6", label="IAS")
        ax.plot(
            self.angle[:count],
            self.carrier.analysis.reconstruction.signal[:count],
            lw=0.9,
            label="reconstructed abnormal signal",
        )
        ax.set_xlabel("carrier angle [rad]")
        ax.set_ylabel("IAS − mean [rad/s]")
        ax.set_title(f"{self.document.get('recording', '')}: {self.verdict}", loc="left")
        _legend_above(ax, 2)
        return figure


@dataclass(frozen=True)
class Identification:
    """The fitted condition of a recording (:func:`planetias.identify`).

    Attributes
    ----------
    verdict : str
        ``healthy``, ``localized fault``, ``eccentricity``, ``both`` or ``inconclusive``.
    document : Mapping
        ``identification.json`` of ``planetias identify``, read-only; :meth:`to_dict` gives
        a copy.
    result : IdentificationResult
        The estimation's own result: the fits, estimates with intervals, evidence and
        adequacy (:mod:`planetias.estimation`).
    ppr : int
        Pulses per revolution of the fitted IAS.
    """

    verdict: str
    document: Mapping[str, Any]
    result: IdentificationResult = field(repr=False)
    ppr: int = 0

    def __post_init__(self) -> None:
        _set(self, document=frozen(self.document))

    @property
    def estimates(self) -> Mapping[str, Any]:
        """Estimates by name (value, std, ci95, unit, note), read-only."""
        from types import MappingProxyType

        return MappingProxyType(dict(self.result.estimates))

    def to_dict(self) -> dict:
        """The document ``planetias identify --json`` prints (a copy)."""
        return thawed(self.document)

    def plot(self, ax=None) -> Figure:
        """The selected model against the measured period average, and the residual below
        (``fit.png``): two panels, on a new figure, a given Figure or two given axes."""
        from planetias.scenarios.reports.identify_figures import fit_figure

        title = f"{self.document.get('recording', '')}: identified {self.verdict}"
        return fit_figure(self.result, title=title, ax=ax)


@dataclass(frozen=True)
class Comparison:
    """The torque balances side by side (:func:`planetias.compare`).

    Attributes
    ----------
    scenario : Scenario
        The scenario compared.
    variants : tuple of VariantResult
        One per torque balance: statics, modes, stability, kurtosis and SER.
    """

    scenario: Scenario
    variants: tuple[VariantResult, ...]

    def __post_init__(self) -> None:
        _set(self, variants=tuple(self.variants))

    def to_dict(self) -> dict:
        """``comparison.json`` of ``planetias compare`` (a copy)."""
        return thawed(
            {"scenario": self.scenario.name, "variants": [v.as_dict() for v in self.variants]}
        )

    def plot(self, ax=None, periods: float = 1.0) -> Figure:
        """Each balance's carrier IAS over ``periods`` abnormal periods; ``ax``: None, a
        Figure or an Axes."""
        figure, ax = _axes_figure(ax)
        from planetias.model.orders import characteristic_orders

        g = self.scenario.parameters.gearset
        spr = self.scenario.simulation.samples_per_revolution
        orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
        abnormal = orders.sun_fault
        count = max(2, round(periods * spr / abnormal))
        drawn = 0
        for v in self.variants:
            if v.carrier_ias is None:
                continue
            n = min(count, v.carrier_ias.size)
            ias = np.asarray(v.carrier_ias[:n])
            ax.plot(v.carrier_angle[:n], ias - ias.mean(), lw=0.8, label=v.variant)
            drawn += 1
        ax.set_xlabel("carrier angle [rad]")
        ax.set_ylabel("carrier IAS − mean [rad/s]")
        ax.set_title(f"{self.scenario.name}: torque balances", loc="left")
        if drawn:
            _legend_above(ax, drawn)
        return figure


@dataclass(frozen=True)
class MeshStiffness:
    """Each planet's mesh stiffness over a carrier revolution (:func:`planetias.mesh_stiffness`).

    Attributes
    ----------
    scenario : Scenario
        Its gear set and condition.
    angle : ndarray
        Carrier angle over one revolution [rad] (read-only).
    sun_planet, ring_planet : ndarray, shape (N, n)
        Mesh stiffness of each planet's meshes [N/m], the condition's fault and eccentricity
        included (read-only).
    """

    scenario: Scenario
    angle: np.ndarray = field(repr=False)
    sun_planet: np.ndarray = field(repr=False)
    ring_planet: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        _set(
            self,
            angle=readonly_array(self.angle),
            sun_planet=readonly_array(self.sun_planet),
            ring_planet=readonly_array(self.ring_planet),
        )

    def to_dict(self) -> dict:
        """Mean, minimum and maximum of each planet's meshes [N/m]."""
        return {
            "scenario": self.scenario.name,
            "unit": "N/m",
            "sun_planet": [_curve(k) for k in self.sun_planet],
            "ring_planet": [_curve(k) for k in self.ring_planet],
        }

    def plot(self, ax=None) -> Figure:
        """Each planet's sun-planet mesh stiffness over a carrier revolution [N/m]; ``ax``:
        None, a Figure or an Axes."""
        figure, ax = _axes_figure(ax)
        for i, k in enumerate(self.sun_planet):
            ax.plot(self.angle, k, lw=0.7, label=f"sun–planet {i + 1}")
        ax.set_xlabel("carrier angle [rad]")
        ax.set_ylabel("mesh stiffness [N/m]")
        ax.set_title(
            f"{self.scenario.name}: {self.scenario.parameters.condition.label}", loc="left"
        )
        _legend_above(ax, len(self.sun_planet))
        return figure


def _curve(k) -> dict:
    return {"mean": float(k.mean()), "min": float(k.min()), "max": float(k.max())}
