"""Identification in two steps: a recording checked and prepared, then fitted and selected.

:func:`identify` (re-exported by :mod:`planetias.api`) is :func:`prepare_identification`
followed by :func:`fit_prepared`; the command line and the batch tasks call the two steps
themselves, to report between them or to reuse one ``Identifier`` for many recordings.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .documents import identification_document
from .inputs import load_scenario, room_recording, settled_ppr
from .results import Identification

if TYPE_CHECKING:  # the rooms' classes, for the annotations only
    from planetias.estimation import MeasuredIAS
    from planetias.scenarios.loader import Scenario
    from planetias.scenarios.pulses.pulse_pipeline import ProcessedPulses

__all__ = [
    "PreparedIdentification",
    "fit_prepared",
    "identification_settings",
    "identify",
    "prepare_identification",
    "tuned_uncertainty",
]

log = logging.getLogger(__name__)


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
    notes : tuple of str
        What the recording's metadata said that may differ from the scenario.
    ppr : int
    """

    scenario: Scenario
    processed: ProcessedPulses
    measured: MeasuredIAS
    notes: tuple[str, ...]
    ppr: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "notes", tuple(self.notes))


def prepare_identification(
    recording,
    scenario,
    *,
    ppr: int | None = None,
    channel: str | None = None,
    repair: bool = False,
    remove_line_error: bool = False,
    encoder=None,
    first_line: int | None = None,
    clock_hz: float | None = None,
) -> PreparedIdentification:
    """The first step of :func:`identify`: check the recording against the scenario, check
    its pulse train, take out a calibration's line errors (or the line-spacing error the
    record itself shows), and measure its noise by kind.

    Raises
    ------
    ValueError
        Bad input: a recording of another gear set (by its metadata), too few pulses, a gap,
        ``remove_line_error`` with ``encoder``.
    """
    from planetias.estimation import MeasuredIAS
    from planetias.scenarios.pulses.pulse_pipeline import (
        gear_protected_orders,
        noise_of,
        process_pulses,
    )
    from planetias.scenarios.recordings.recording_checks import check_metadata

    scenario = load_scenario(scenario)
    data = room_recording(recording, channel, ppr, clock_hz)
    spr = settled_ppr(data, ppr, scenario)
    if first_line is not None and (isinstance(first_line, bool) or first_line < 0):
        raise ValueError(f"first_line={first_line!r} must be a line index >= 0")
    notes = check_metadata(data, scenario)
    protect = gear_protected_orders(scenario, spr)
    processed = process_pulses(
        data,
        spr,
        repair=repair,
        remove_line_error=bool(remove_line_error),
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


def _settings_fields() -> tuple[dict[str, Any], dict[str, list[str]]]:
    """``IdentificationSettings``' fields with their defaults, and the fields of the
    settings nested in it (a field whose default is itself a dataclass, such as the
    solver's) by name, with the field that holds them."""
    from planetias.estimation import IdentificationSettings

    defaults: dict[str, Any] = {}
    for f in dataclasses.fields(IdentificationSettings):
        if not f.init:
            continue
        if f.default is not dataclasses.MISSING:
            defaults[f.name] = f.default
        elif f.default_factory is not dataclasses.MISSING:
            defaults[f.name] = f.default_factory()
        else:
            defaults[f.name] = dataclasses.MISSING
    nested: dict[str, list[str]] = {}
    for name, default in defaults.items():
        if dataclasses.is_dataclass(default) and not isinstance(default, type):
            for g in dataclasses.fields(default):
                if g.init and g.name not in defaults:
                    nested.setdefault(g.name, []).append(name)
    return defaults, nested


def _coerced(name: str, value: Any, default: Any) -> Any:
    """A list where the field holds a tuple becomes a tuple; one string there is refused."""
    if isinstance(default, tuple):
        if isinstance(value, str):
            raise TypeError(f"{name}={value!r} must be a sequence of names, not one string")
        if isinstance(value, list):
            return tuple(value)
    return value


def identification_settings(**settings: Any):
    """:class:`~planetias.estimation.IdentificationSettings` from keyword settings.

    Every field of ``IdentificationSettings`` is a keyword, and so is every field of a
    settings object it holds (``max_iterations`` of its solver's), unless that name is
    ambiguous; ``IdentificationSettings`` (and the nested settings) validate the values.

    Raises
    ------
    TypeError
        An unknown keyword, naming it and the valid ones; a nested setting given both alone
        and within its settings object.
    ValueError
        A value the settings refuse (their message).
    """
    from planetias.estimation import IdentificationSettings

    defaults, nested = _settings_fields()
    direct: dict[str, Any] = {}
    inner: dict[str, dict[str, Any]] = {}
    for name, value in settings.items():
        if name in defaults:
            direct[name] = _coerced(name, value, defaults[name])
        elif len(nested.get(name, ())) == 1:
            inner.setdefault(nested[name][0], {})[name] = value
        else:
            valid = sorted([*defaults, *(n for n, at in nested.items() if len(at) == 1)])
            raise TypeError(
                f"unknown identification setting {name!r}; the settings are {', '.join(valid)}"
            )
    for holder, values in inner.items():
        if holder in direct:
            raise TypeError(f"give {holder}= or {', '.join(sorted(values))}=, not both")
        direct[holder] = dataclasses.replace(defaults[holder], **values)
    return IdentificationSettings(**direct)


def fit_prepared(
    prepared: PreparedIdentification, identifier=None, *, settings=None, progress=None
) -> Identification:
    """The second step of :func:`identify`: fit and select.

    Parameters
    ----------
    prepared : PreparedIdentification
    identifier : Identifier, optional
        One built before, reused for recordings of the same scenario and PPR; its settings
        are the ones used.
    settings : IdentificationSettings, optional
        How to identify, for a new identifier (default :func:`identification_settings`'s);
        with ``identifier``, they must be the identifier's own.
    progress : callable, optional
        ``progress(stage, iteration, cost)`` after every iteration.

    Raises
    ------
    ValueError
        ``settings`` other than the given identifier's, or an identifier of another PPR.
    """
    if identifier is None:
        settings = identification_settings() if settings is None else settings
        identifier = _identifier(prepared.scenario, prepared.ppr, settings)
    elif settings is not None and settings != identifier.settings:
        raise ValueError(
            "settings differ from the identifier's own (an Identifier is built with its "
            f"settings): {settings!r} against {identifier.settings!r}; give one of them"
        )
    if identifier.ppr != prepared.ppr:
        raise ValueError(f"the identifier is of ppr={identifier.ppr}, the recording {prepared.ppr}")
    from planetias.estimation import RecordingError
    from planetias.fault_site import locate_identified_fault

    source = prepared.measured.source
    log.info("identifying %s: %d IAS samples", source, prepared.measured.size)
    try:
        result = identifier.identify(prepared.measured, progress=progress)
    except RecordingError as error:
        mismatch = _mismatched_calibration(prepared, error)
        if mismatch is None:
            raise
        raise RecordingError(mismatch, error.quality) from None
    document = identification_document(result, source, prepared.scenario.name)
    document = locate_identified_fault(document, prepared)
    return Identification(document["verdict"], document, result, prepared.ppr)


def _identifier(scenario, ppr: int, settings):
    """The identifier of a scenario's gear set, PPR and settings: built once per process for
    a scenario without a baseline (:func:`_shared_identifier`), so that a notebook's second
    identification of the same gearbox starts fitting at once (its model, resolution check and
    model floor, about 7 s on the paper's set, are the identifier's and do not depend on the
    recording)."""
    if scenario.baseline_file is not None:  # its report is read afresh: it may be rewritten
        from planetias.estimation import Identifier

        return Identifier(
            scenario.parameters,
            scenario.simulation,
            ppr,
            settings,
            baseline=tuned_uncertainty(scenario),
        )
    from planetias import estimation

    return _shared_identifier(
        estimation.Identifier, scenario.parameters, scenario.simulation, int(ppr), settings
    )


@functools.lru_cache(maxsize=4)
def _shared_identifier(cls, parameters, simulation, ppr: int, settings):
    return cls(parameters, simulation, ppr, settings)


def tuned_uncertainty(scenario):
    """The :class:`~planetias.estimation.baseline_fold.TunedUncertainty` of the baseline a
    tuned scenario names (``baseline.file``), or None for a scenario no baseline tuned.

    Raises
    ------
    FileNotFoundError, ValueError
        The report is missing or not a baseline report (its path named).
    """
    if scenario.baseline_file is None:
        return None
    from planetias.estimation.baseline_fold import TunedUncertainty
    from planetias.scenarios.reports.baseline_report import read_baseline_report

    report = read_baseline_report(scenario.baseline_file)
    return TunedUncertainty(
        report["names"],
        report["covariance"],
        report["source"],
        report["recordings"],
        report["position_branches"],
    )


def _mismatched_calibration(prepared: PreparedIdentification, error) -> str | None:
    """The refusal of a recording the fixed pattern limits after ``--encoder`` applied a
    calibration whose pattern is not the recording's: what limits is that calibration, which
    is of another disc (or the disc remounted), not the absence of one. None otherwise."""
    from planetias.estimation import RecordingError

    correction = prepared.processed.encoder
    quality = getattr(error, "quality", None)
    if type(error) is not RecordingError or quality is None:
        return None  # a recording of another gear set (RecordingMismatchError) says so itself
    if correction is None or correction.matches is not False:
        return None
    if getattr(quality, "limiting_noise", "") != "fixed pattern" or not quality.noise_at_orders:
        return None
    at = quality.noise_at_orders[0]
    return (
        f"{prepared.measured.source}: too noisy with --encoder {correction.path}: the period "
        f"average shows the abnormal order {quality.abnormal_order:g} at SNR "
        f"{quality.snr_abnormal:.2f} and the meshing order {quality.mesh_order:g} at SNR "
        f"{quality.snr_mesh:.2f}; at order {at['order']:g} the encoder's fixed line pattern "
        f"({at['pattern_rad_per_s']:.3g} rad/s, white noise {at['white_rad_per_s']:.3g}) "
        "limits because the calibration does not match this encoder: its line pattern "
        f"correlates at {correction.correlation:.2f} with the recording's (a calibration of "
        "another disc, or of this one remounted); calibrate this encoder (planetias "
        "encoder-calibrate with a no-load or light-load recording of it, then --encoder)"
    )


def identify(
    recording,
    scenario,
    *,
    first_line: int | None = None,
    ppr: int | None = None,
    channel: str | None = None,
    clock_hz: float | None = None,
    repair: bool = False,
    remove_line_error: bool = False,
    encoder=None,
    progress: Callable[[str, int, float], None] | None = None,
    **settings: Any,
) -> Identification:
    """Fit the model to a recording's carrier IAS and select the condition (Section 7).

    The healthy, localized-fault, eccentricity and both models are fitted by trust-region
    least squares on exact derivatives (the whole record for ``mode='multiple_shooting'``)
    and one is selected by BIC (or AIC); the verdict is ``inconclusive`` when even the best
    leaves a residual its noise cannot explain. :func:`prepare_identification` and
    :func:`fit_prepared` are its two steps.

    Parameters
    ----------
    recording : Recording or path
    scenario : Scenario, str or path
        The gear set, shafts, damping and operating point; its condition is ignored but for
        its eccentricity model.
    first_line : int, optional
        Encoder line of the first pulse (default the recording's ``first_pulse_line``, else 1).
    ppr : int, optional
    channel : str, optional
        The file's encoder channel, for a path.
    clock_hz : float, optional
        The counter's clock [Hz] of a file of ticks that does not say it, for a path.
    repair : bool
        Fill missing and drop doubled pulses first.
    remove_line_error : bool
        Remove the line-spacing error the record itself shows, away from the gear orders
        (the record's own estimate; not with ``encoder``).
    encoder : path, optional
        A calibration file of ``planetias encoder-calibrate``, applied first.
    progress : callable, optional
        ``progress(stage, iteration, cost)`` after every iteration of a fit.
    **settings
        Any field of :class:`planetias.estimation.IdentificationSettings` (``mode``,
        ``criterion``, ``nuisance``, ``eccentricity_model``, ``adequacy_threshold``,
        ``remove_drift``, ``fault_candidates``, ...) and of the settings it holds
        (``max_iterations`` of the solver's), validated by them
        (:func:`identification_settings`).

    Raises
    ------
    TypeError
        An unknown setting (the message lists the valid ones).
    RecordingError
        Too short or too noisy to identify anything (``error.quality`` says why), or a
        recording of another gear set (``RecordingMismatchError``).
    ConvergenceError
        The selected candidate's own fit did not converge.
    """
    chosen = identification_settings(**settings)
    prepared = prepare_identification(
        recording,
        scenario,
        ppr=ppr,
        channel=channel,
        repair=repair,
        remove_line_error=remove_line_error,
        encoder=encoder,
        first_line=first_line,
        clock_hz=clock_hz,
    )
    return fit_prepared(prepared, settings=chosen, progress=progress)
