"""The public API: from a scenario to a simulation, a recording, a diagnosis and a fit.

Every function takes a scenario as a :class:`~planetias.scenarios.loader.Scenario` or as what
:func:`load_scenario` takes (a shipped name such as ``"paper/sun_fault"`` or a YAML path), and
returns a result of :mod:`planetias.results` with ``.to_dict()`` (the document the command
line's ``--json`` prints) and ``.plot(ax=None)`` (a matplotlib Figure). Nothing here prints
unless ``quiet=False``; nothing imports matplotlib until a figure is drawn.

Examples
--------
>>> import planetias
>>> recording = planetias.record("paper/sun_fault", seed=1)          # doctest: +SKIP
>>> fit = planetias.identify(recording, "paper/healthy")            # doctest: +SKIP
>>> fit.verdict, fit.estimates["tooth_stiffness_loss"].value        # doctest: +SKIP
>>> fit.plot()                                                      # doctest: +SKIP
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .documents import diagnosis_document, identification_document
from .results import (
    Comparison,
    Diagnosis,
    Identification,
    MeshStiffness,
    Recording,
    Simulation,
)

__all__ = [
    "VARIANTS",
    "PreparedIdentification",
    "characteristic_orders",
    "compare",
    "diagnose",
    "fit_prepared",
    "identification_settings",
    "identify",
    "load_scenario",
    "mesh_stiffness",
    "prepare_identification",
    "read_recording",
    "record",
    "simulate",
]

log = logging.getLogger(__name__)

#: The model variants :func:`compare` runs by default: the three torque balances, and Lin and
#: Parker's translational-torsional model.
VARIANTS = ("paper", "classical", "pin_compliant", "translational_torsional")


# -- scenarios -----------------------------------------------------------------------------------
def load_scenario(name_or_path: Any, overrides: Iterable[str] | None = None):
    """A scenario from a shipped name, a YAML file or a Scenario, with ``--set``-style overrides.

    Parameters
    ----------
    name_or_path : str, path-like or Scenario
        ``"paper/sun_fault"``, ``"my_gearbox.yaml"``, or a Scenario (returned with the
        overrides applied).
    overrides : iterable of str, optional
        ``"KEY=VALUE"`` items, the value parsed as YAML, e.g.
        ``["condition.sun_fault.stiffness_loss=0.2"]``.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        One line naming the file, the key and the bad value.
    """
    from planetias.scenarios.loader import Scenario
    from planetias.scenarios.loader import load_scenario as load

    if isinstance(overrides, str):
        raise TypeError(f"overrides={overrides!r} must be a list of 'KEY=VALUE' strings")
    overrides = [] if overrides is None else list(overrides)
    if any(not isinstance(o, str) for o in overrides):
        raise TypeError(f"overrides={overrides!r} must be a list of 'KEY=VALUE' strings")
    if isinstance(name_or_path, Scenario):
        return name_or_path.with_overrides(overrides) if overrides else name_or_path
    if not isinstance(name_or_path, str | os.PathLike):
        raise TypeError(f"scenario={name_or_path!r} must be a Scenario, a shipped name or a path")
    return load(name_or_path, overrides=overrides)


def characteristic_orders(scenario):
    """The gear set's characteristic orders [cycles/carrier revolution] (Table 2).

    Returns
    -------
    CharacteristicOrders
        ``sun_fault`` (the abnormal order ``O_as``), ``mesh`` (``O_m``), ``sun_relative``.
    """
    from planetias.model.orders import characteristic_orders as orders

    g = load_scenario(scenario).gearset
    return orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)


def mesh_stiffness(scenario, samples: int = 2048) -> MeshStiffness:
    """Each planet's sun-planet and ring-planet mesh stiffness over one carrier revolution.

    The scenario's condition is included (the fault's tooth, Eq. 14's eccentricity).

    Parameters
    ----------
    scenario : Scenario, str or path
    samples : int
        Points over the revolution.
    """
    from planetias.model.dynamics import PlanetaryModel

    if isinstance(samples, bool) or int(samples) != samples or samples < 8:
        raise ValueError(f"samples={samples!r} must be an integer >= 8")
    scenario = load_scenario(scenario)
    model = PlanetaryModel(scenario.parameters)
    angle = np.linspace(0.0, 2 * np.pi, int(samples), endpoint=False)
    sun, ring = model.mesh_stiffness.map(int(samples))(angle, model.nominal_parameters)
    return MeshStiffness(scenario, angle, np.asarray(sun), np.asarray(ring))


# -- simulation -------------------------------------------------------------------------------
def simulate(scenario, *, floquet: bool = True, quiet: bool = True) -> Simulation:
    """Simulate a scenario from its periodic steady state (or its transient, as it says).

    Parameters
    ----------
    scenario : Scenario, str or path
    floquet : bool
        Compute every Floquet multiplier of the orbit (one more integration).
    quiet : bool
        No progress on stderr.

    Raises
    ------
    SimulationError
        The integration failed; ``UnstableOrbitError`` for an unstable orbit.
    """
    from planetias.scenarios.simulation_report import simulate_scenario

    scenario = load_scenario(scenario)
    run = simulate_scenario(scenario, quiet=quiet, floquet=floquet)
    return Simulation(scenario, run.solution, run)


def record(
    scenario,
    seed: int | None = None,
    *,
    sample_rate: float | None = None,
    signal: str = "ttl",
    noise: float = 0.0,
    rise_time: float = 0.0,
    quiet: bool = True,
) -> Recording:
    """What the carrier encoder would record: ``planetias record`` without the file.

    The scenario is simulated and its edges get the encoder's artefacts (its own line
    pattern, then the seeded jitter, IAS noise and counter quantization). ``.save(path)``
    writes it and its truth.

    Parameters
    ----------
    scenario : Scenario, str or path
    seed : int, optional
        Seed of the noise, jitter and quantization (default ``encoder.seed``).
    sample_rate : float, optional
        Also form the A/B/Z channels a DAQ at this rate [Hz] would hold (saved instead of
        the edge times).
    signal, noise, rise_time
        The sampled channels' form: ``'ttl'`` or ``'sine'``, rms noise [fraction of the
        amplitude], TTL edge ramp [s].
    quiet : bool
        No progress on stderr.
    """
    from planetias.scenarios.recorder import record_scenario

    recorded = record_scenario(
        load_scenario(scenario),
        seed,
        sample_rate=sample_rate,
        signal=signal,
        noise=noise,
        rise_time=rise_time,
        quiet=quiet,
    )
    truth = recorded.truth("", "")
    return Recording(recorded.recording, truth, recorded)


def read_recording(path, *, ppr: int | None = None, channel: str | None = None) -> Recording:
    """Read an encoder recording (CSV, NPZ, HDF5, MATLAB, TDMS, WAV; recognised by content).

    Parameters
    ----------
    path : path-like
    ppr : int, optional
        Pulses per revolution, when the file does not say (must agree when it does).
    channel : str, optional
        A channel name or index, or ``"A,B[,Z]"`` for sampled quadrature channels.

    Raises
    ------
    ValueError
        One line naming the file and what is wrong where.
    """
    import json
    from pathlib import Path

    from planetias.scenarios.recording_io import read_recording as read

    data = read(path, ppr=ppr, channel=channel)
    truth_path = Path(path).with_name(f"{Path(path).name}.truth.json")
    truth = None
    if truth_path.is_file():
        try:
            truth = json.loads(truth_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as error:
            log.warning("%s: truth file not read: %s", truth_path, error)
    return Recording(data, truth if isinstance(truth, dict) else None)


# -- diagnosis and identification ---------------------------------------------------------------
def _room_recording(recording, channel: str | None = None, ppr: int | None = None):
    """The rooms' Recording of a path, a face Recording or a rooms' Recording."""
    if isinstance(recording, Recording):
        return recording.data
    if isinstance(recording, str | os.PathLike):
        return read_recording(recording, ppr=ppr, channel=channel).data
    if hasattr(recording, "pulse_times") and hasattr(recording, "counter_values"):
        return recording
    raise TypeError(
        f"recording={type(recording).__name__} must be a Recording, a path or IAS samples"
    )


def _settled_ppr(data, ppr: int | None, scenario) -> int:
    chosen = ppr if ppr is not None else data.ppr
    chosen = scenario.encoder.ppr if chosen is None else chosen
    if data.ppr is not None and ppr is not None and ppr != data.ppr:
        raise ValueError(f"{data.source}: ppr={ppr} disagrees with the recording's {data.ppr}")
    return int(chosen)


def diagnose(
    recording_or_ias,
    scenario,
    *,
    ppr: int | None = None,
    channel: str | None = None,
    repair: bool = False,
    remove_line_error: bool = False,
    encoder=None,
    quiet: bool = True,
) -> Diagnosis:
    """The paper's chain and a verdict: kurtosis (Table 3), SER (Table 4), TSA indicators.

    Parameters
    ----------
    recording_or_ias : Recording, path or array_like
        A recording, or carrier IAS samples [rad/s] on the encoder's equal-angle grid.
    scenario : Scenario, str or path
        Its gear set gives the orders; its encoder the PPR when nothing else does.
    ppr : int, optional
        Pulses (samples) per revolution.
    channel : str, optional
        The file's encoder channel, for a path (:func:`read_recording`).
    repair, remove_line_error : bool
        Fill missing and drop doubled pulses; remove the encoder's line-spacing error
        estimated from the record itself.
    encoder : path, optional
        A calibration file of ``planetias encoder-calibrate``: its line errors are taken out
        of the edge times first (its PPR must be the recording's).
    quiet : bool
        No progress on stderr.
    """
    from planetias.diagnostics import diagnose_carrier_ias
    from planetias.scenarios.progress import step
    from planetias.scenarios.pulse_pipeline import (
        gear_protected_orders,
        minimum_pulses,
        process_pulses,
    )
    from planetias.scenarios.recording_checks import check_metadata, check_orders

    scenario = load_scenario(scenario)
    orders = characteristic_orders(scenario)
    processed = None
    notes: list[str] = []
    if isinstance(recording_or_ias, np.ndarray | list | tuple):
        speed = np.asarray(recording_or_ias, dtype=float)
        spr = int(scenario.encoder.ppr if ppr is None else ppr)
        if speed.ndim != 1 or speed.size < spr or not np.all(np.isfinite(speed)):
            raise ValueError(
                f"IAS of shape {speed.shape}: give at least one revolution ({spr} samples) "
                "of finite speeds [rad/s]"
            )
        angle = np.arange(speed.size) * 2 * np.pi / spr
        uncorrected = None
    else:
        data = _room_recording(recording_or_ias, channel, ppr)
        spr = _settled_ppr(data, ppr, scenario)
        notes = check_metadata(data, scenario)
        need, why = minimum_pulses(orders, spr)
        protect = gear_protected_orders(scenario, spr) if remove_line_error else ()
        with step("checking the pulse train", quiet=quiet):
            processed = process_pulses(
                data,
                spr,
                repair=repair,
                remove_line_error=remove_line_error,
                protect_orders=protect,
                min_pulses=need,
                min_pulses_reason=why,
                encoder=None if encoder is None else str(encoder),
            )
        speed, angle = processed.ias.speed, processed.ias.angle
        uncorrected = processed.uncorrected_speed()
    log.info("diagnosing %d IAS samples at %d per revolution", speed.size, spr)
    with step("analysing the IAS", quiet=quiet):
        carrier = diagnose_carrier_ias(
            speed, spr, orders.sun_fault, orders.mesh, orders.sun_relative, uncorrected=uncorrected
        )
        g = scenario.gearset
        check = None
        if speed.size / spr * g.ring_teeth / g.sun_teeth >= 4.0:
            check = check_orders(speed, scenario, spr)
    document = diagnosis_document(scenario, processed, carrier, speed, spr, check, notes)
    return Diagnosis(document["verdict"], document, carrier, angle, speed, orders, processed)


@dataclass(frozen=True)
class PreparedIdentification:
    """A recording checked and turned into what the fit reads (:func:`prepare_identification`).

    Attributes
    ----------
    scenario : Scenario
    processed : ProcessedPulses
        The pulse train, its quality report and IAS.
    measured : MeasuredIAS
        The IAS with its line numbers and noise by kind, as the fit reads it.
    notes : list of str
        What the recording's metadata said that may differ from the scenario.
    ppr : int
    """

    scenario: Any
    processed: Any
    measured: Any
    notes: list
    ppr: int


def prepare_identification(
    recording,
    scenario,
    *,
    ppr: int | None = None,
    channel: str | None = None,
    repair: bool = False,
    encoder=None,
    first_line: int | None = None,
) -> PreparedIdentification:
    """The first step of :func:`identify`: check the recording against the scenario, check
    its pulse train, take out a calibration's line errors, and measure its noise by kind.

    Raises
    ------
    ValueError
        Bad input: a recording of another gear set (by its metadata), too few pulses, a gap.
    """
    from planetias.estimation import MeasuredIAS
    from planetias.scenarios.pulse_pipeline import gear_protected_orders, noise_of, process_pulses
    from planetias.scenarios.recording_checks import check_metadata

    scenario = load_scenario(scenario)
    data = _room_recording(recording, channel, ppr)
    spr = _settled_ppr(data, ppr, scenario)
    if first_line is not None and (isinstance(first_line, bool) or first_line < 0):
        raise ValueError(f"first_line={first_line!r} must be a line index >= 0")
    notes = check_metadata(data, scenario)
    protect = gear_protected_orders(scenario, spr)
    processed = process_pulses(
        data,
        spr,
        repair=repair,
        min_pulses=3,
        encoder=None if encoder is None else str(encoder),
        first_line=first_line,
        protect_orders=protect,
    )
    first = first_line
    if first is None:
        first = int(data.metadata.get("first_pulse_line", 1))
    speed = np.asarray(processed.ias.speed)
    noise = noise_of(processed, protect)
    measured = MeasuredIAS(speed, first + 1 + np.arange(speed.size), spr, data.source, noise)
    return PreparedIdentification(scenario, processed, measured, notes, spr)


def identification_settings(
    *,
    mode: str = "periodic",
    criterion: str = "bic",
    nuisance: Sequence[str] | None = None,
    max_iterations: int = 40,
):
    """:class:`~planetias.estimation.IdentificationSettings` from :func:`identify`'s options."""
    from planetias.estimation import IdentificationSettings
    from planetias.estimation.solve import GaussNewtonSettings

    if isinstance(max_iterations, bool) or int(max_iterations) != max_iterations:
        raise ValueError(f"max_iterations={max_iterations!r} must be an integer >= 1")
    if max_iterations < 1:
        raise ValueError(f"max_iterations={max_iterations!r} must be an integer >= 1")
    kwargs: dict[str, Any] = {
        "mode": mode,
        "criterion": criterion,
        "solver": GaussNewtonSettings(max_iterations=int(max_iterations)),
    }
    if nuisance is not None:
        if isinstance(nuisance, str):
            raise TypeError(f"nuisance={nuisance!r} must be a sequence of names")
        kwargs["nuisance"] = tuple(nuisance)
    return IdentificationSettings(**kwargs)


def fit_prepared(
    prepared: PreparedIdentification, identifier=None, *, settings=None, progress=None
):
    """The second step of :func:`identify`: fit and select (an ``Identifier`` may be reused
    for recordings of the same scenario and PPR)."""
    from planetias.estimation import Identifier

    if identifier is None:
        settings = identification_settings() if settings is None else settings
        s = prepared.scenario
        identifier = Identifier(s.parameters, s.simulation, prepared.ppr, settings)
    source = prepared.measured.source
    log.info("identifying %s: %d IAS samples", source, prepared.measured.size)
    result = identifier.identify(prepared.measured, progress=progress)
    document = identification_document(result, source, prepared.scenario.name)
    return Identification(document["verdict"], document, result, prepared.ppr)


def identify(
    recording,
    scenario,
    *,
    mode: str = "periodic",
    criterion: str = "bic",
    nuisance: Sequence[str] | None = None,
    max_iterations: int = 40,
    first_line: int | None = None,
    ppr: int | None = None,
    channel: str | None = None,
    repair: bool = False,
    encoder=None,
    progress: Callable[[str, int, float], None] | None = None,
) -> Identification:
    """Fit the model to a recording's carrier IAS and select the condition (Section 7).

    The healthy, localized-fault, eccentricity and both models are fitted by Gauss-Newton
    (multiple shooting for ``mode='multiple_shooting'``) and one is selected by BIC (or
    AIC); the verdict is ``inconclusive`` when even the best leaves a residual its noise
    cannot explain. :func:`prepare_identification` and :func:`fit_prepared` are its two
    steps.

    Parameters
    ----------
    recording : Recording or path
    scenario : Scenario, str or path
        The gear set, shafts, damping and operating point; its condition is ignored.
    mode : {'periodic', 'multiple_shooting'}
    criterion : {'bic', 'aic'}
    nuisance : sequence of str, optional
        Nuisance unknowns (default ``input_speed, load_torque, mesh_damping_ratio,
        mesh_stiffness_factor, encoder_offset``).
    max_iterations : int
        Gauss-Newton iterations per fit.
    first_line : int, optional
        Encoder line of the first pulse (default the recording's ``first_pulse_line``, else 1).
    ppr : int, optional
    channel : str, optional
        The file's encoder channel, for a path.
    repair : bool
        Fill missing and drop doubled pulses first.
    encoder : path, optional
        A calibration file of ``planetias encoder-calibrate``, applied first.
    progress : callable, optional
        ``progress(stage, iteration, cost)`` after every Gauss-Newton step.

    Raises
    ------
    RecordingError
        Too short or too noisy to identify anything (``error.quality`` says why), or a
        recording of another gear set (``RecordingMismatchError``).
    ConvergenceError
        The selected candidate's own fit did not converge.
    """
    settings = identification_settings(
        mode=mode, criterion=criterion, nuisance=nuisance, max_iterations=max_iterations
    )
    prepared = prepare_identification(
        recording,
        scenario,
        ppr=ppr,
        channel=channel,
        repair=repair,
        encoder=encoder,
        first_line=first_line,
    )
    return fit_prepared(prepared, settings=settings, progress=progress)


def compare(scenario, variants: Sequence[str] | None = None, *, quiet: bool = True) -> Comparison:
    """One scenario under each torque balance (and the translational model), side by side.

    Parameters
    ----------
    scenario : Scenario, str or path
    variants : sequence of str, optional
        From :data:`VARIANTS` (default all of them).
    quiet : bool
        No progress on stderr.
    """
    from planetias.scenarios.torque_balance_comparison import compare_variants

    chosen = list(VARIANTS if variants is None else variants)
    unknown = [v for v in chosen if v not in VARIANTS]
    if unknown or not chosen:
        raise ValueError(f"variants={chosen!r}: choose from {', '.join(VARIANTS)}")
    scenario = load_scenario(scenario)
    return Comparison(scenario, compare_variants(scenario, chosen, quiet=quiet))
