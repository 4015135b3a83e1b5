"""What every API function starts from: a scenario and a recording, however they are given."""

from __future__ import annotations

import logging
import os
from collections.abc import Mapping
from typing import Any

from .results import Recording

__all__ = [
    "characteristic_orders",
    "load_scenario",
    "read_recording",
    "room_recording",
    "settled_ppr",
]

log = logging.getLogger(__name__)

#: Largest ``RECORDING.truth.json`` read [bytes] (what ``record`` writes is about 2 kB).
_TRUTH_BYTES = 2**20


def load_scenario(scenario: Any, overrides: Any = None, **keywords: Any):
    """A scenario from a shipped name, a YAML file, a document or a Scenario, with overrides.

    Parameters
    ----------
    scenario : str, path-like, mapping or Scenario
        ``"paper/sun_fault"``, ``"my_gearbox.yaml"``, a scenario document (the YAML's
        content as a dict, validated like the file), or a Scenario (returned with the
        overrides applied after its own).
    overrides : mapping or sequence of str, optional
        ``{"condition.sun_fault.stiffness_loss": 0.2}``: dotted keys to values in the file's
        units (the primary form), or the command line's ``"KEY=VALUE"`` items (the value
        parsed as YAML), e.g. ``["condition.sun_fault.stiffness_loss=0.2"]``.
    **keywords
        More overrides, applied after ``overrides``, the dots of a key spelled ``__``:
        ``condition__sun_fault__stiffness_loss=0.2``.

    Returns
    -------
    Scenario
        ``.overrides`` lists every override as ``"KEY=VALUE"`` text, in order.

    Raises
    ------
    ScenarioError
        One line naming the file, the key and the bad value.
    TypeError
        A scenario or overrides of another type (one string of overrides included).
    """
    from planetias.scenarios.loader import Scenario, scenario_from_dict
    from planetias.scenarios.loader import load_scenario as load
    from planetias.scenarios.overrides import keyword_overrides, override_texts

    items = override_texts(overrides) + override_texts(keyword_overrides(keywords))
    if isinstance(scenario, Scenario):
        return scenario.with_overrides(items) if items else scenario
    if isinstance(scenario, Mapping):
        return scenario_from_dict(dict(scenario), source="<dict>", overrides=items)
    if not isinstance(scenario, str | os.PathLike):
        raise TypeError(
            f"scenario={scenario!r} must be a Scenario, a shipped name, a path or a document dict"
        )
    return load(scenario, overrides=items)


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


def read_recording(
    path, *, ppr: int | None = None, channel: str | int | None = None, clock_hz=None
) -> Recording:
    """Read an encoder recording (CSV, NPZ, HDF5, MATLAB, TDMS, WAV; recognised by content).

    Parameters
    ----------
    path : path-like
    ppr : int, optional
        Pulses per revolution, when the file does not say (must agree when it does).
    channel : str or int, optional
        A channel name or index, or ``"A,B[,Z]"`` for sampled quadrature channels (names
        matched without regard to case).
    clock_hz : float, optional
        The counter's clock [Hz] of a file of ticks that does not say it (must agree when it
        does).

    Raises
    ------
    ValueError
        One line naming the file and what is wrong where.
    """
    from pathlib import Path

    from planetias.scenarios.recordings.input_files import parse_json, read_input_text, shown_path
    from planetias.scenarios.recordings.recording_io import read_recording as read

    data = read(path, ppr=ppr, channel=channel, clock_hz=clock_hz)
    truth_path = Path(os.fsdecode(path))
    truth_path = truth_path.with_name(f"{truth_path.name}.truth.json")
    truth = None
    if truth_path.is_file():
        try:
            shown = shown_path(truth_path)
            truth = parse_json(read_input_text(truth_path, "truth file", _TRUTH_BYTES), shown)
        except (OSError, ValueError) as error:
            log.warning("truth file not read: %s", error)
    return Recording(data, truth if isinstance(truth, dict) else None)


def room_recording(
    recording,
    channel: str | None = None,
    ppr: int | None = None,
    clock_hz: float | None = None,
    *,
    what: str = "a path",
):
    """The rooms' ``PulseRecording`` of a path, a face Recording or a ``PulseRecording``.

    ``clock_hz`` is the counter's clock of a path read; ``what`` completes the refusal of
    anything else (``diagnose`` also takes IAS samples).
    """
    if isinstance(recording, Recording):
        return recording.data
    if isinstance(recording, str | os.PathLike):
        return read_recording(recording, ppr=ppr, channel=channel, clock_hz=clock_hz).data
    if hasattr(recording, "pulse_times") and hasattr(recording, "counter_values"):
        return recording
    raise TypeError(f"recording={type(recording).__name__} must be a Recording or {what}")


def settled_ppr(data, ppr: int | None, scenario) -> int:
    chosen = ppr if ppr is not None else data.ppr
    chosen = scenario.encoder.ppr if chosen is None else chosen
    if data.ppr is not None and ppr is not None and ppr != data.ppr:
        raise ValueError(f"{data.source}: ppr={ppr} disagrees with the recording's {data.ppr}")
    return int(chosen)
