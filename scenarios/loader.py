"""Load a scenario: YAML file -> validated document -> frozen SI dataclasses.

>>> from planetias.scenarios.loader import load_scenario
>>> s = load_scenario("paper/sun_fault", overrides=["condition.sun_fault.stiffness_loss=0.2"])
>>> s.parameters.condition.sun_fault.stiffness_loss
0.2

Units are converted here, once (docs/architecture.md, Conventions). Errors raised by the model's own
validation while the dataclasses are built (``GearGeometryError``, ``ValueError``) come back as
one-line :class:`~planetias.scenarios.schema.ScenarioError` naming the file and, where it can
be told, the key.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planetias.model.geometry import PlanetaryGearSet
from planetias.model.parameters import PlanetaryModelParameters, SimulationSettings

from .feasibility import check_meshing, check_record_memory
from .overrides import apply_overrides, keyword_overrides, overridden_keys, override_texts
from .sections import (
    EncoderSettings,
    SectionReader,
    read_condition,
    read_gearset,
    read_options,
    read_simulation_and_encoder,
    read_stiffness,
    read_supports,
)
from .shipped import SCENARIO_DIR, resolve_scenario, shipped_scenarios
from .validation import validate_document
from .yamlio import load_yaml_file

__all__ = [
    "SCENARIO_DIR",
    "EncoderSettings",
    "Scenario",
    "load_scenario",
    "resolve_scenario",
    "scenario_from_dict",
    "shipped_scenarios",
]


@dataclass(frozen=True)
class Scenario:
    """A validated scenario, in SI.

    Attributes
    ----------
    name : str
        Short name (the file's ``name``, else its stem).
    description : str
        What the scenario is.
    source : str
        Where it came from: a path (relative to the working directory when under it) or
        ``"<dict>"``.
    parameters : PlanetaryModelParameters
        Everything the dynamic model needs.
    simulation : SimulationSettings
        How to run it; ``samples_per_revolution`` is the encoder's PPR.
    encoder : EncoderSettings
        The encoder and its artefacts.
    document : dict
        The validated document with every default filled in, in the file's units (treat as
        read-only; ``scenario_from_dict(s.document)`` rebuilds the same scenario).
    overrides : tuple of str
        The ``--set`` overrides applied, in order.
    baseline_file : str or None
        The report of the baseline that tuned it (``baseline.file``, resolved against the
        scenario's folder).
    """

    name: str
    description: str
    source: str
    parameters: PlanetaryModelParameters
    simulation: SimulationSettings
    encoder: EncoderSettings
    document: dict[str, Any] = field(compare=False, repr=False)
    overrides: tuple[str, ...] = ()
    baseline_file: str | None = None

    @property
    def gearset(self) -> PlanetaryGearSet:
        """Shortcut to ``parameters.gearset``."""
        return self.parameters.gearset

    @property
    def condition_label(self) -> str:
        """'healthy', 'localized fault', 'eccentricity' or 'both'."""
        return self.parameters.condition.label

    def with_overrides(self, overrides: Any = None, **keywords: Any) -> Scenario:
        """A new scenario from this one with more overrides, applied after its own.

        Parameters
        ----------
        overrides : mapping, iterable of str or str, optional
            ``{"dotted.key": value}`` or ``"KEY=VALUE"`` items (:func:`.overrides.override_texts`).
        **keywords
            More, the dots spelled ``__`` (``operating__load_torque_Nm=50``).

        Returns
        -------
        Scenario
            Its ``overrides`` are this one's followed by the new ones.
        """
        extra = _override_items(overrides) + override_texts(keyword_overrides(keywords))
        return scenario_from_dict(
            self.document, source=self.source, overrides=self.overrides + extra
        )


def _build(
    document: dict[str, Any],
    source: str,
    overrides: tuple[str, ...],
    overridden: frozenset[str] = frozenset(),
) -> Scenario:
    r = SectionReader(document, source, overridden)
    gearset = read_gearset(r)
    check_meshing(gearset, document, overridden, source)
    check_record_memory(document, overridden, source)
    shafts, damping, operating = read_supports(r, gearset.material)
    parameters = r.make(
        PlanetaryModelParameters,
        "condition",
        gearset=gearset,
        shafts=shafts,
        damping=damping,
        operating=operating,
        condition=read_condition(r),
        stiffness=read_stiffness(r),
        options=read_options(r),
    )
    simulation, encoder = read_simulation_and_encoder(r)
    name = document.get("name") or (Path(source).stem if source != "<dict>" else "scenario")
    return Scenario(
        name=name,
        description=document.get("description") or "",
        source=source,
        parameters=parameters,
        simulation=simulation,
        encoder=encoder,
        document=document,
        overrides=overrides,
        baseline_file=r.beside("baseline.file"),
    )


# -- public API ----------------------------------------------------------------------------
def _override_items(overrides: Any) -> tuple[str, ...]:
    """``KEY=VALUE`` items of overrides given as one such string, items or a mapping."""
    return (overrides,) if isinstance(overrides, str) else override_texts(overrides)


def scenario_from_dict(document: Any, source: str = "<dict>", overrides: Any = ()) -> Scenario:
    """Validate a parsed scenario document and build the :class:`Scenario`.

    Parameters
    ----------
    document : mapping
        The parsed YAML (not modified).
    source : str
        Name for messages and :attr:`Scenario.source`.
    overrides : iterable of str, or mapping
        ``"dotted.key=value"`` overrides (or ``{"dotted.key": value}``) applied before
        validation.

    Raises
    ------
    ScenarioError
        One line naming ``source``, the key and the value.
    """
    overrides = _override_items(overrides)
    raw = apply_overrides(document, overrides)
    overridden = overridden_keys(overrides)
    validated = validate_document(raw, source, overridden)
    return _build(validated, source, overrides, overridden)


def load_scenario(path: str | os.PathLike[str], overrides: Any = ()) -> Scenario:
    """Load a scenario file (or a shipped scenario by name) with optional overrides.

    Parameters
    ----------
    path : str or path-like
        A YAML file, or a shipped name such as ``"paper/healthy"``.
    overrides : iterable of str, or mapping
        ``"dotted.key=value"`` overrides (values parsed as YAML), or ``{"dotted.key": value}``.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        One line naming the file, the key and the value (YAML errors with their line).
    """
    file, shown = resolve_scenario(path)
    return scenario_from_dict(load_yaml_file(file, shown), source=shown, overrides=overrides)
