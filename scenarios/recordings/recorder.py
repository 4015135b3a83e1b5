"""A scenario's simulated encoder recording, its truth, and the bytes of its file.

:func:`record_scenario` is what ``planetias record`` does: simulate the scenario's edges
(:func:`planetias.model.encoder_edges.ideal_edge_times`), add the scenario's encoder artefacts
(the encoder's own line pattern, then the seeded jitter, noise and counter quantization), and
describe what was simulated in a truth document. Optionally the edges become the A/B/Z channels
a DAQ would have sampled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "SIGNALS",
    "RecordedScenario",
    "record_scenario",
    "simulated_edges",
    "truth_document",
]

#: Forms of a sampled channel (``record --signal``).
SIGNALS = ("ttl", "sine")


@dataclass(frozen=True)
class RecordedScenario:
    """A simulated recording and what it was simulated from.

    Attributes
    ----------
    recording : Recording
        The edge times (with ticks when the scenario's encoder has a counter clock).
    sampled : SampledForm or None
        The A/B/Z channels, when a sample rate was given.
    scenario : Scenario
        What was simulated.
    seed : int
        Seed of the noise, jitter and quantization.
    sampling : dict or None
        The sampled form's settings (rate [Hz], signal, noise fraction, rise time [s]).
    """

    recording: Any
    sampled: Any
    scenario: Any
    seed: int
    sampling: dict | None = None

    def truth(self, out: Path | str, fmt: str | None = None) -> dict:
        """The truth document for this recording written as ``out`` (plain JSON data)."""
        out = Path(out)
        doc = truth_document(
            self.scenario,
            self.seed,
            self.recording,
            out,
            self.scenario.simulation.carrier_revolutions,
            fmt,
        )
        if self.sampled is not None:
            doc["recording"]["sampled"] = {
                **(self.sampling or {}),
                "start_time_s": self.sampled.start_time,
                "samples": int(self.sampled.channels.shape[1]),
                "channels": ["A", "B", "Z"],
                "index_line": 0,
                "counter": "none: the DAQ's samples replace the counter",
            }
        return doc


def record_scenario(
    scenario,
    seed: int | None = None,
    *,
    sample_rate: float | None = None,
    signal: str = "ttl",
    noise: float = 0.0,
    rise_time: float = 0.0,
    truth_name: str | None = None,
    quiet: bool = True,
) -> RecordedScenario:
    """Simulate a scenario and record it with its encoder.

    Parameters
    ----------
    scenario : Scenario
        The scenario (its ``encoder`` section sets the artefacts).
    seed : int, optional
        Seed of the noise, jitter and quantization (default the scenario's
        ``encoder.seed``); the line pattern is the encoder's own, the same for every seed.
    sample_rate : float, optional
        Also form the A/B/Z channels a DAQ sampling at this rate would hold [Hz]; the
        counter is then left out (the samples replace it).
    signal : {'ttl', 'sine'}
        Sampled channels: a 0-1 V square wave or a 1 Vpp sine.
    noise : float
        Sampled channels: rms white noise as a fraction of the amplitude [-].
    rise_time : float
        Sampled TTL channels: duration of each edge's ramp [s].
    truth_name : str, optional
        The truth file's name, stored in the recording's metadata.
    quiet : bool
        No progress on stderr.

    Raises
    ------
    ValueError
        A bad setting, naming it and its value.
    SimulationError
        The simulation failed (an unstable orbit included).
    """
    from planetias.model.encoder_edges import FIRST_EDGE_LINE

    from ...infrastructure.progress import step
    from .line_error_file import load_line_errors
    from .recording_checks import gearset_metadata
    from .recording_io import simulated_recording
    from .write_formats import sampled_form

    if seed is not None and (isinstance(seed, bool) or int(seed) != seed or seed < 0):
        raise ValueError(f"seed={seed!r} must be a non-negative integer")
    if sample_rate is not None and not (math.isfinite(sample_rate) and sample_rate > 0):
        raise ValueError(f"sample_rate={sample_rate!r} must be a positive number [Hz]")
    if signal not in SIGNALS:
        raise ValueError(f"signal={signal!r} is not one of {list(SIGNALS)}")
    if not (math.isfinite(noise) and noise >= 0):
        raise ValueError(f"noise={noise!r} must be a number >= 0")
    if not (math.isfinite(rise_time) and rise_time >= 0):
        raise ValueError(f"rise_time={rise_time!r} must be a number >= 0 [s]")
    e = scenario.encoder
    seed = e.seed if seed is None else int(seed)
    offsets = None if e.line_error_file is None else load_line_errors(e.line_error_file, e.ppr)
    edges = simulated_edges(scenario, quiet=quiet)
    with step("adding the encoder artefacts", quiet=quiet):
        metadata = {
            "scenario": scenario.name,
            "seed": seed,
            "first_pulse_line": FIRST_EDGE_LINE,
            "gearset": gearset_metadata(scenario),
        }
        if truth_name is not None:
            metadata["truth"] = truth_name
        try:
            recording = simulated_recording(
                edges,
                e.ppr,
                counter_clock_Hz=None if sample_rate is not None else e.counter_clock_Hz,
                line_error_rms_rad=e.line_error_rms_rad,
                timing_jitter_s=e.timing_jitter_s,
                ias_noise_rad_per_s=e.ias_noise_rad_per_s,
                seed=seed,
                line_pattern_seed=e.line_pattern_seed,
                line_offsets=offsets,
                source=f"planetias record {scenario.name}",
                metadata=metadata,
            )
            sampled = sampling = None
            if sample_rate is not None:
                sampled = sampled_form(
                    recording, sample_rate, kind=signal, noise=noise, rise_time=rise_time, seed=seed
                )
                sampling = {
                    "sample_rate_hz": sample_rate,
                    "signal": signal,
                    "noise_fraction_of_amplitude": noise,
                    "rise_time_s": rise_time,
                }
        except ValueError as error:
            raise ValueError(f"{scenario.source}: encoder: {error}") from None
    return RecordedScenario(recording, sampled, scenario, seed, sampling)


def simulated_edges(scenario, quiet: bool = True):
    """The scenario's ideal encoder edges [s], ``R PPR + 1`` of them, the first at line
    :data:`~planetias.model.encoder_edges.FIRST_EDGE_LINE`
    (:func:`~planetias.model.encoder_edges.ideal_edge_times`).

    Raises
    ------
    SimulationError
        The simulation failed (an unstable orbit included).
    """
    from planetias.model.dynamics import PlanetaryModel
    from planetias.model.encoder_edges import ideal_edge_times

    from ...infrastructure.progress import step

    with step("building the model", quiet=quiet):
        model = PlanetaryModel(scenario.parameters)
    revolutions = scenario.simulation.carrier_revolutions
    with step(f"simulating {revolutions:g} carrier revolutions", quiet=quiet):
        return ideal_edge_times(model, scenario.simulation, scenario.encoder.ppr)


def _true_line_errors(scenario, seed: int) -> list[float] | None:
    """The line offsets [rad] the recording's disc has, line 0 the index line (None for
    ideal lines): the file's, or those drawn from the seeds, as the artefacts laid them."""
    from planetias.diagnostics.encoder_artefacts import line_offsets

    from .line_error_file import load_line_errors

    e = scenario.encoder
    if e.line_error_file is not None:
        return load_line_errors(e.line_error_file, e.ppr).tolist()
    if not e.line_error_rms_rad:
        return None
    drawn = line_offsets(
        e.ppr, e.line_error_rms_rad, seed=seed, line_pattern_seed=e.line_pattern_seed
    )
    return drawn.tolist()


def truth_document(
    scenario, seed: int, recording, out: Path, revolutions: float, fmt: str | None = None
) -> dict:
    """What ``FILE.truth.json`` says about a simulated recording (plain JSON data)."""
    from planetias import __version__
    from planetias.model.encoder_edges import FIRST_EDGE_LINE

    from ..pulses.pulse_pipeline import scenario_orders

    p = scenario.parameters
    ecc = p.condition.sun_eccentricity
    g = p.gearset
    orders = scenario_orders(scenario)
    ratio = 1.0 + g.ring_teeth / g.sun_teeth
    e = scenario.encoder
    return {
        "scenario": scenario.name,
        "source": scenario.source,
        "overrides": list(scenario.overrides),
        "condition": {
            "label": p.condition.label,
            "fault_locations": list(p.condition.fault_locations),
            **{
                f"{where}_fault": _fault_truth(g, getattr(p.condition, f"{where}_fault"))
                for where in ("sun", "planet", "ring")
            },
            "sun_eccentricity": None
            if ecc is None
            else {
                "model": ecc.model,
                "depth": ecc.depth,
                "phase_deg": math.degrees(ecc.phase),
                "eccentricity_um": ecc.eccentricity * 1e6,
            },
        },
        "operating": {
            "input_speed_rpm": p.operating.input_speed * 60 / (2 * math.pi),
            "load_torque_Nm": p.operating.load_torque,
            "carrier_speed_rad_per_s": p.operating.input_speed / ratio,
        },
        "torque_balance": p.options.torque_balance,
        "orders": {
            "abnormal": orders.sun_fault,
            "mesh": orders.mesh,
            "sun_relative": orders.sun_relative,
            "planet_fault": orders.planet_fault,
            "ring_fault": orders.ring_fault,
        },
        "encoder": {
            "ppr": e.ppr,
            "counter_clock_Hz": e.counter_clock_Hz,
            "line_error_rms_rad": e.line_error_rms_rad,
            "timing_jitter_s": e.timing_jitter_s,
            "ias_noise_rad_per_s": e.ias_noise_rad_per_s,
            "line_pattern_seed": e.line_pattern_seed,
            "line_error_file": e.line_error_file,
            "line_errors_rad": _true_line_errors(scenario, seed),
        },
        "seed": seed,
        "recording": {
            "file": out.name,
            "format": fmt or out.suffix.lower().lstrip("."),
            "pulses": recording.n_pulses,
            "carrier_revolutions": revolutions,
            "first_pulse_line": FIRST_EDGE_LINE,
            "ticks": recording.ticks is not None,
        },
        "planetias_version": __version__,
    }


def _fault_truth(gearset, fault) -> dict | None:
    """A tooth fault as the truth file says it: where, what kind, how large.

    ``stiffness_loss`` as given (None for a ``thickness`` or ``spall`` fault whose loss comes
    from its geometry: then ``implied_stiffness_loss`` is the one simulated, with the
    geometry's sizes [mm]).
    """
    if fault is None:
        return None
    out = {"tooth": fault.tooth}
    if fault.location == "planet":
        out["planet"] = fault.planet
    out.update(kind=fault.kind, stiffness_loss=fault.stiffness_loss)
    if fault.kind == "thickness":
        out["thickness_reduction_mm"] = fault.thickness_reduction * 1e3
    elif fault.kind == "spall":
        for dim in ("depth", "width", "length"):
            out[f"spall_{dim}_mm"] = getattr(fault, f"spall_{dim}") * 1e3
    if fault.stiffness_loss is None:
        from planetias.model.tooth_fault import tooth_fault_profiles

        out["implied_stiffness_loss"] = float(tooth_fault_profiles(gearset, fault)[0])
    return out
