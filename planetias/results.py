"""What the public API returns: results with ``.to_dict()`` and ``.plot()``.

Every result holds the rooms' own objects (a ``Solution``, a ``Recording``, an estimation
``Identification``, ...) and adds two things: ``to_dict()``, the same plain-JSON document the
command line's ``--json`` prints, and ``plot(ax=None)``, a :class:`matplotlib.figure.Figure`
drawn by the figure modules of :mod:`planetias.scenarios` (matplotlib is imported only then,
and no backend is selected: a notebook shows the figure, a script saves it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "Comparison",
    "Diagnosis",
    "Identification",
    "MeshStiffness",
    "Recording",
    "Simulation",
]


def _axes_figure(ax):
    """The figure of ``ax``, or a new one-panel figure and its axes (backend-free)."""
    if ax is not None:
        return ax.figure, ax
    from matplotlib.figure import Figure

    figure = Figure(figsize=(9, 3.4), layout="constrained")
    return figure, figure.add_subplot()


@dataclass(frozen=True)
class Simulation:
    """A simulated record of a scenario (:func:`planetias.simulate`).

    Attributes
    ----------
    scenario : Scenario
        What was simulated.
    solution : Solution
        Every body's angle and speed on the carrier-angle grid, the mesh forces
        (:class:`planetias.model.simulation.Solution`).
    run : SimulationRun
        The model and simulator behind it (reusable for more runs).
    """

    scenario: Any
    solution: Any
    run: Any = field(repr=False)

    def to_dict(self) -> dict:
        """``summary.json`` of ``planetias run``: speeds, static balance, kurtosis, SER."""
        from planetias.scenarios.simulation_report import summary

        return summary(self.run)

    def plot(self, ax=None, revolutions: float = 5.0):
        """The carrier IAS fluctuation over ``revolutions`` carrier turns (like Fig. 9)."""
        from planetias.scenarios.simulation_report import carrier_ias_figure

        return carrier_ias_figure(self.run, revolutions, ax=ax)


@dataclass(frozen=True)
class Recording:
    """An encoder recording (:func:`planetias.record`, :func:`planetias.read_recording`).

    Attributes
    ----------
    data : planetias.scenarios.recording.Recording
        Edge times, counter ticks, PPR and metadata as read or simulated.
    truth : dict or None
        What was simulated (``FILE.truth.json``), for a simulated recording.
    recorded : RecordedScenario or None
        The simulation behind a simulated recording (its sampled channels, if any).
    """

    data: Any
    truth: dict | None = None
    recorded: Any = field(default=None, repr=False)

    @property
    def pulse_times(self):
        """Rising-edge times [s]."""
        return self.data.pulse_times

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

        from planetias.scenarios.atomic import atomic_write_files
        from planetias.scenarios.recording_io import format_of, recording_bytes
        from planetias.scenarios.write_formats import FORMAT_NAMES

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
        """Source, pulses, PPR, counter clock, metadata and the truth (if simulated)."""
        from planetias.scenarios.jsondata import jsonable

        return jsonable(
            {
                "source": self.source,
                "pulses": self.data.n_pulses,
                "ppr": self.ppr,
                "clock_hz": self.data.clock_frequency,
                "metadata": self.data.metadata,
                "truth": self.truth,
            }
        )

    def plot(self, ax=None):
        """The carrier IAS of the raw pulse train (elapsed-time method) against its angle."""
        from planetias.diagnostics import ias_from_pulse_times

        if self.ppr is None:
            raise ValueError(f"{self.source}: the recording does not say its ppr: plot needs it")
        figure, ax = _axes_figure(ax)
        ias = ias_from_pulse_times(self.pulse_times, self.ppr)
        ax.plot(ias.angle, ias.speed, lw=0.6)
        ax.set_xlabel("carrier angle [rad]")
        ax.set_ylabel("carrier IAS [rad/s]")
        ax.set_title(f"{self.source}: {self.data.n_pulses} pulses at ppr={self.ppr}")
        ax.set_xlim(0, float(np.max(ias.angle)))
        return figure


@dataclass(frozen=True)
class Diagnosis:
    """The paper's chain and a verdict on one recording (:func:`planetias.diagnose`).

    Attributes
    ----------
    verdict : str
        ``healthy``, ``localized fault``, ``eccentricity``, ``both`` or ``inconclusive``.
    document : dict
        The full report (``summary.json`` of ``planetias diagnose``).
    carrier : CarrierDiagnosis
        Spectra, reconstruction, kurtosis, SER, TSA indicators and the verdict's evidence.
    angle, speed : ndarray
        The analysed carrier IAS [rad, rad/s].
    orders : CharacteristicOrders
        The gear set's orders.
    processed : ProcessedPulses or None
        The pulse train behind it (None when IAS was given).
    """

    verdict: str
    document: dict
    carrier: Any = field(repr=False)
    angle: Any = field(repr=False)
    speed: Any = field(repr=False)
    orders: Any = field(repr=False)
    processed: Any = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """The report ``planetias diagnose --json`` prints."""
        return self.document

    def plot(self, ax=None, revolutions: float = 5.0):
        """The reconstructed abnormal signal over the IAS (like Fig. 12), verdict in the title."""
        figure, ax = _axes_figure(ax)
        n = self.carrier.n_used
        spr = round(2 * 3.141592653589793 / (self.angle[1] - self.angle[0]))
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
        ax.set_title(f"{self.document.get('recording', '')}: {self.verdict}")
        ax.legend(loc="upper right", fontsize="small")
        return figure


@dataclass(frozen=True)
class Identification:
    """The fitted condition of a recording (:func:`planetias.identify`).

    Attributes
    ----------
    verdict : str
        ``healthy``, ``localized fault``, ``eccentricity``, ``both`` or ``inconclusive``.
    document : dict
        ``identification.json`` of ``planetias identify``.
    result : planetias.estimation.Identification
        The fits, estimates with intervals, evidence and adequacy.
    ppr : int
        Pulses per revolution of the fitted IAS.
    """

    verdict: str
    document: dict
    result: Any = field(repr=False)
    ppr: int = 0

    @property
    def estimates(self) -> dict:
        """Estimates by name (value, std, ci95, unit, note)."""
        return self.result.estimates

    def to_dict(self) -> dict:
        """The document ``planetias identify --json`` prints."""
        return self.document

    def plot(self, ax=None):
        """The selected model against the measured period average: ``fit.png`` (with the
        residual below) on a new figure, the fit alone into given axes."""
        if ax is None:
            from planetias.scenarios.identify_figures import fit_figure

            return fit_figure(self.result, title=str(self.document.get("recording", "")))
        figure, ax = _axes_figure(ax)
        curves = self.result.fit_curves
        angle = np.asarray(curves["angle"])
        mean = float(np.mean(curves["measured"]))
        what = "period average" if self.result.mode == "periodic" else "record"
        ax.plot(angle, curves["measured"] - mean, lw=0.7, color="0.35", label=f"measured ({what})")
        ax.plot(
            angle, curves["predicted"] - mean, lw=0.8, color="C3", label=f"{self.verdict} model"
        )
        ax.set_xlabel("carrier angle [rad]")
        ax.set_ylabel("carrier IAS − mean [rad/s]")
        ax.set_xlim(angle[0], angle[-1])
        ax.set_title(f"{self.document.get('recording', '')}: identified {self.verdict}")
        ax.legend(loc="upper right", fontsize="small")
        return figure


@dataclass(frozen=True)
class Comparison:
    """The torque balances side by side (:func:`planetias.compare`).

    Attributes
    ----------
    scenario : Scenario
        The scenario compared.
    variants : list of VariantResult
        One per torque balance: statics, modes, stability, kurtosis and SER.
    """

    scenario: Any
    variants: list

    def to_dict(self) -> dict:
        """``comparison.json`` of ``planetias compare``."""
        return {"scenario": self.scenario.name, "variants": [v.as_dict() for v in self.variants]}

    def plot(self, ax=None, periods: float = 1.0):
        """Each balance's carrier IAS over ``periods`` abnormal periods."""
        figure, ax = _axes_figure(ax)
        g = self.scenario.parameters.gearset
        spr = self.scenario.simulation.samples_per_revolution
        abnormal = g.planets * g.ring_teeth / g.sun_teeth
        count = max(2, round(periods * spr / abnormal))
        for v in self.variants:
            if v.carrier_ias is None:
                continue
            n = min(count, v.carrier_ias.size)
            ias = np.asarray(v.carrier_ias[:n])
            ax.plot(v.carrier_angle[:n], ias - ias.mean(), lw=0.8, label=v.variant)
        ax.set_xlabel("carrier angle [rad]")
        ax.set_ylabel("carrier IAS − mean [rad/s]")
        ax.set_title(f"{self.scenario.name}: torque balances")
        ax.legend(loc="upper right", fontsize="small")
        return figure


@dataclass(frozen=True)
class MeshStiffness:
    """Each planet's mesh stiffness over a carrier revolution (:func:`planetias.mesh_stiffness`).

    Attributes
    ----------
    scenario : Scenario
        Its gear set and condition.
    angle : ndarray
        Carrier angle over one revolution [rad].
    sun_planet, ring_planet : ndarray, shape (N, n)
        Mesh stiffness of each planet's meshes [N/m], the condition's fault and eccentricity
        included.
    """

    scenario: Any
    angle: Any = field(repr=False)
    sun_planet: Any = field(repr=False)
    ring_planet: Any = field(repr=False)

    def to_dict(self) -> dict:
        """Mean, minimum and maximum of each planet's meshes [N/m]."""
        return {
            "scenario": self.scenario.name,
            "unit": "N/m",
            "sun_planet": [_curve(k) for k in self.sun_planet],
            "ring_planet": [_curve(k) for k in self.ring_planet],
        }

    def plot(self, ax=None):
        """Each planet's sun-planet mesh stiffness over a carrier revolution [N/m]."""
        figure, ax = _axes_figure(ax)
        for i, k in enumerate(self.sun_planet):
            ax.plot(self.angle, k, lw=0.7, label=f"sun–planet {i + 1}")
        ax.set_xlabel("carrier angle [rad]")
        ax.set_ylabel("mesh stiffness [N/m]")
        ax.set_title(f"{self.scenario.name}: {self.scenario.parameters.condition.label}")
        ax.legend(loc="lower right", fontsize="small")
        return figure


def _curve(k) -> dict:
    return {"mean": float(k.mean()), "min": float(k.min()), "max": float(k.max())}
