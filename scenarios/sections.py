"""A validated scenario document's sections as the model's frozen SI dataclasses.

Each ``read_*`` function takes one section (or a few that belong together) of a document
:func:`~planetias.scenarios.validation.validate_document` has checked, through a
:class:`SectionReader` that converts values to SI (:func:`~planetias.scenarios.schema.to_si`)
and turns the model's own ``ValueError`` or ``GearGeometryError`` into a one-line
:class:`~planetias.scenarios.errors.ScenarioError` naming the file and, where it can be told,
the key. :mod:`.loader` assembles the :class:`~planetias.scenarios.loader.Scenario` from them.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planetias.model.geometry import Material, PlanetaryGearSet
from planetias.model.parameters import (
    BearingSupports,
    Condition,
    DampingRatios,
    ModelOptions,
    OperatingPoint,
    PlanetToothFault,
    RingToothFault,
    ShaftSupports,
    SimulationSettings,
    StiffnessOptions,
    SunEccentricity,
    SunToothFault,
    TorsionalShaft,
)

from .errors import ScenarioError, show_value
from .schema import to_si

__all__ = [
    "PER_PLANET_KEYS",
    "EncoderSettings",
    "SectionReader",
    "read_condition",
    "read_gearset",
    "read_options",
    "read_simulation_and_encoder",
    "read_stiffness",
    "read_supports",
]


@dataclass(frozen=True)
class EncoderSettings:
    """The carrier encoder and the artefacts added to its pulse times.

    Parameters
    ----------
    ppr : int
        Pulses per revolution [-] (the paper's rig: 2500).
    counter_clock_Hz : float or None
        Clock of the counter that time-stamps the rising edges [Hz]; ``None`` is ideal
        (unquantized) timing.
    line_error_rms_rad : float
        RMS error of the encoder's line positions [rad].
    timing_jitter_s : float
        RMS jitter of each edge time [s].
    ias_noise_rad_per_s : float
        RMS white noise added to the IAS [rad/s].
    seed : int
        Seed of the random numbers of the artefacts [-].
    line_pattern_seed : int
        Seed of the line-spacing pattern alone [-]: a property of the disc, independent of
        ``seed``, so recordings of one encoder share it.
    line_error_file : str or None
        File of the line errors [rad] (instead of ``line_error_rms_rad``), as resolved from the
        scenario's folder.
    """

    ppr: int = 2500
    counter_clock_Hz: float | None = None
    line_error_rms_rad: float = 0.0
    timing_jitter_s: float = 0.0
    ias_noise_rad_per_s: float = 0.0
    seed: int = 0
    line_pattern_seed: int = 0
    line_error_file: str | None = None

    def __post_init__(self) -> None:
        if isinstance(self.ppr, bool) or not isinstance(self.ppr, int) or self.ppr < 16:
            raise ValueError(f"ppr={self.ppr!r} must be an integer >= 16")
        clock = self.counter_clock_Hz
        if clock is not None and not (math.isfinite(clock) and clock > 0):
            raise ValueError(f"counter_clock_Hz={clock!r} must be > 0 or None")
        for name in ("line_error_rms_rad", "timing_jitter_s", "ias_noise_rad_per_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}={value!r} must be a finite number >= 0")
        for name in ("seed", "line_pattern_seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"{name}={value!r} must be a non-negative integer")
        if self.line_error_file is not None and self.line_error_rms_rad > 0:
            raise ValueError(
                f"line_error_file={self.line_error_file!r} and line_error_rms_rad="
                f"{self.line_error_rms_rad!r}: give one of them"
            )


# -- model errors -> ScenarioError -----------------------------------------------------------
_ATTRIBUTE_KEYS = {
    "planets": "gearset.planets",
    "sun_teeth": "gearset.teeth.sun",
    "planet_teeth": "gearset.teeth.planet",
    "ring_teeth": "gearset.teeth.ring",
    "module": "gearset.module_mm",
    "pressure_angle": "gearset.pressure_angle_deg",
    "face_width": "gearset.face_width_mm",
    "masses": "gearset.masses_kg",
    "given_inertias": "gearset.inertias_kg_m2",
    "center_distance": "gearset.center_distance_mm",
    "profile_shift": "gearset.profile_shift",
    "ring_tip": "gearset.ring_tip",
    "youngs_modulus": "gearset.material.youngs_modulus_GPa",
    "poisson_ratio": "gearset.material.poisson_ratio",
    "sun_fault.tooth": "condition.sun_fault.tooth",
    "planet_fault.tooth": "condition.planet_fault.tooth",
    "planet_fault.planet": "condition.planet_fault.planet",
    "ring_fault.tooth": "condition.ring_fault.tooth",
}
_MEMBERS = ("sun", "planet", "ring", "carrier")
PER_PLANET_KEYS = (
    "gearset.planet_position_error_deg",
    "gearset.mesh_phase_error_cycles",
    "model.planet_pin_stiffnesses_N_per_m",
)
"""Keys holding one value per planet (an empty list: the symmetric carrier)."""

_MESSAGE_KEYS = (
    ("planets collide", "gearset.planets"),
    ("cannot be equally spaced", "gearset.teeth"),
    ("from its profile shifts", "gearset.profile_shift"),
    ("contact ratio", "gearset"),
    ("planet_pin_stiffnesses", "model.planet_pin_stiffnesses_N_per_m"),
    ("brake_inertia", "shafts.brake_inertia_kg_m2"),
)


def _infer_key(message: str, default: str, document: Mapping[str, Any]) -> str:
    match = re.match(r"\s*([A-Za-z_][\w.]*)=", message)
    if match and match.group(1) in _ATTRIBUTE_KEYS:
        return _ATTRIBUTE_KEYS[match.group(1)]
    teeth = re.search(r"external gear with teeth=(\d+)", message)
    if teeth:
        counts = document["gearset"]["teeth"]
        for member in ("sun", "planet"):
            if counts[member] == int(teeth.group(1)):
                return f"gearset.teeth.{member}"
    for fragment, key in _MESSAGE_KEYS:
        if fragment in message:
            return key
    return default


def _construct(cls: type, key: str, source: str, document: Mapping[str, Any], **kwargs: Any) -> Any:
    """``cls(**kwargs)``, with a ValueError re-raised as a one-line ScenarioError."""
    try:
        return cls(**kwargs)
    except ValueError as error:
        message = " ".join(str(error).split())
        where = _infer_key(message, key, document)
        raise ScenarioError(f"{where}: {message}", source=source, key=where) from None


def _get(document: Mapping[str, Any], path: str) -> Any:
    """The value at ``path``; None for a key the document leaves out (no default)."""
    node: Any = document
    for part in path.split("."):
        node = node.get(part) if isinstance(node, Mapping) else None
    return node


def _shaft(document: Mapping[str, Any], name: str, shear_modulus: float, source: str):
    path = f"shafts.{name}"
    shaft = _get(document, path)
    if "torsional_stiffness_Nm_per_rad" in shaft:
        stiffness = to_si(
            f"{path}.torsional_stiffness_Nm_per_rad", shaft["torsional_stiffness_Nm_per_rad"]
        )
        return _construct(TorsionalShaft, path, source, document, stiffness=stiffness)
    try:
        return TorsionalShaft.from_dimensions(
            to_si(f"{path}.diameter_mm", shaft["diameter_mm"]),
            to_si(f"{path}.length_mm", shaft["length_mm"]),
            shear_modulus,
        )
    except ValueError as error:
        raise ScenarioError(f"{path}: {error}", source=source, key=path) from None


class SectionReader:
    """The document's values in SI (:meth:`si`) and its sections as the dataclasses they
    describe (:meth:`make`, a bad value named by its key)."""

    def __init__(self, document: dict[str, Any], source: str, overridden: frozenset[str]):
        self.document, self.source, self.overridden = document, source, overridden

    def si(self, path: str) -> Any:
        return to_si(path, _get(self.document, path))

    def make(self, cls: type, key: str, **kwargs: Any) -> Any:
        return _construct(cls, key, self.source, self.document, **kwargs)

    def beside(self, key: str) -> Any:
        """A file the scenario names: a ``--set`` one from the working folder, the
        scenario's own from the scenario's folder."""
        value = self.si(key)
        return value if key in self.overridden else _beside(value, self.source)


def read_gearset(r: SectionReader) -> PlanetaryGearSet:
    si, make, document, source = r.si, r.make, r.document, r.source
    planets = _get(document, "gearset.planets")
    for path in PER_PLANET_KEYS:
        values = _get(document, path)
        if values and len(values) != planets:
            raise ScenarioError(
                f"{path}: {show_value(list(values))} has {len(values)} entries, needs one per "
                f"planet ({planets})",
                source=source,
                key=path,
            )

    material = make(
        Material,
        "gearset.material",
        youngs_modulus=si("gearset.material.youngs_modulus_GPa"),
        poisson_ratio=si("gearset.material.poisson_ratio"),
    )
    gearset = make(
        PlanetaryGearSet,
        "gearset",
        planets=si("gearset.planets"),
        sun_teeth=si("gearset.teeth.sun"),
        planet_teeth=si("gearset.teeth.planet"),
        ring_teeth=si("gearset.teeth.ring"),
        module=si("gearset.module_mm"),
        pressure_angle=si("gearset.pressure_angle_deg"),
        face_width=si("gearset.face_width_mm"),
        masses=tuple(si(f"gearset.masses_kg.{m}") for m in _MEMBERS),
        center_distance=si("gearset.center_distance_mm"),
        sun_profile_shift=si("gearset.profile_shift.sun"),
        planet_profile_shift=si("gearset.profile_shift.planet"),
        ring_profile_shift=si("gearset.profile_shift.ring"),
        ring_tip=si("gearset.ring_tip"),
        material=material,
        planet_clearance=si("gearset.planet_clearance_mm"),
        planet_position_errors=si("gearset.planet_position_error_deg"),
        mesh_phase_errors=si("gearset.mesh_phase_error_cycles"),
        given_inertias=tuple(si(f"gearset.inertias_kg_m2.{m}") for m in _MEMBERS),
    )
    return gearset


def read_supports(r: SectionReader, material) -> tuple:
    """The shafts and pins, the damping ratios and the operating point."""
    si, make, document, source = r.si, r.make, r.document, r.source
    shear = si("shafts.shear_modulus_GPa")
    shear = material.shear_modulus if shear is None else shear
    shafts = make(
        ShaftSupports,
        "model.planet_pin_stiffness_N_per_m",
        sun=_shaft(document, "sun", shear, source),
        ring=_shaft(document, "ring", shear, source),
        carrier=_shaft(document, "carrier", shear, source),
        planet_pin_stiffness=si("model.planet_pin_stiffness_N_per_m"),
        planet_pin_stiffnesses=si("model.planet_pin_stiffnesses_N_per_m"),
        brake_inertia=si("shafts.brake_inertia_kg_m2"),
    )
    damping = make(
        DampingRatios,
        "damping",
        torsional=si("damping.torsional_ratio"),
        mesh=si("damping.mesh_ratio"),
        planet_pin=si("damping.planet_pin_ratio"),
    )
    operating = make(
        OperatingPoint,
        "operating",
        input_speed=si("operating.input_speed_rpm"),
        load_torque=si("operating.load_torque_Nm"),
    )
    return shafts, damping, operating


def read_condition(r: SectionReader) -> Condition:
    """The tooth faults and the sun's eccentricity of ``condition``."""
    si, make, document = r.si, r.make, r.document
    condition = document["condition"]
    eccentricity = None
    faults = {}
    for gear, cls in (
        ("sun", SunToothFault),
        ("planet", PlanetToothFault),
        ("ring", RingToothFault),
    ):
        if f"{gear}_fault" not in condition:
            continue
        p = f"condition.{gear}_fault"
        extra = {"planet": si(f"{p}.planet")} if gear == "planet" else {}
        faults[f"{gear}_fault"] = make(
            cls,
            p,
            tooth=si(f"{p}.tooth"),
            stiffness_loss=si(f"{p}.stiffness_loss"),
            kind=si(f"{p}.kind"),
            thickness_reduction=si(f"{p}.thickness_reduction_mm"),
            spall_depth=si(f"{p}.spall_depth_mm"),
            spall_width=si(f"{p}.spall_width_mm"),
            spall_length=si(f"{p}.spall_length_mm"),
            **extra,
        )
    if "sun_eccentricity" in condition:
        p = "condition.sun_eccentricity"
        eccentricity = make(
            SunEccentricity,
            p,
            depth=si(f"{p}.depth"),
            phase=si(f"{p}.phase_deg"),
            model=si(f"{p}.model"),
            eccentricity=si(f"{p}.eccentricity_um"),
        )
    return make(Condition, "condition", sun_eccentricity=eccentricity, **faults)


def read_stiffness(r: SectionReader) -> StiffnessOptions:
    si, make = r.si, r.make
    method = si("mesh_stiffness.method")
    constant = {
        "sun_planet": si("mesh_stiffness.constant_N_per_m.sun_planet"),
        "ring_planet": si("mesh_stiffness.constant_N_per_m.ring_planet"),
    }
    return make(
        StiffnessOptions,
        "mesh_stiffness",
        method=method,
        constant_sun_planet=constant["sun_planet"] or 0.0,
        constant_ring_planet=constant["ring_planet"] or 0.0,
        fillet_foundation=si("mesh_stiffness.fillet_foundation"),
        fourier_harmonics=si("mesh_stiffness.fourier_harmonics"),
        fault_harmonics=si("mesh_stiffness.fault_harmonics"),
        factor=si("mesh_stiffness.factor"),
    )


def read_options(r: SectionReader) -> ModelOptions:
    si, make = r.si, r.make
    return make(
        ModelOptions,
        "model",
        torque_balance=si("model.torque_balance"),
        dofs=si("model.dofs"),
        gyroscopic=si("model.gyroscopic"),
        bearings=make(
            BearingSupports,
            "model.bearings",
            **{m: si(f"model.bearings.{m}_N_per_m") for m in ("sun", "ring", "carrier")},
            **{
                f"{m}_damping": si(f"model.bearings.{m}_damping_ratio")
                for m in ("sun", "ring", "carrier")
            },
        ),
    )


def read_simulation_and_encoder(r: SectionReader) -> tuple:
    si, make = r.si, r.make
    simulation = make(
        SimulationSettings,
        "simulation",
        integrator=si("simulation.integrator"),
        carrier_revolutions=si("simulation.carrier_revolutions"),
        rtol=si("simulation.rtol"),
        atol=si("simulation.atol"),
        steady_state=si("simulation.steady_state"),
        jit=si("simulation.jit"),
        samples_per_revolution=si("encoder.ppr"),
    )
    encoder = make(
        EncoderSettings,
        "encoder",
        ppr=si("encoder.ppr"),
        counter_clock_Hz=si("encoder.counter_clock_MHz"),
        line_error_rms_rad=si("encoder.line_error_urad_rms"),
        timing_jitter_s=si("encoder.timing_jitter_ns"),
        ias_noise_rad_per_s=si("encoder.ias_noise_rad_per_s"),
        seed=si("encoder.seed"),
        line_pattern_seed=si("encoder.line_pattern_seed"),
        # a file named by --set is the user's, from the working folder; the scenario's own
        # from the scenario's folder
        line_error_file=r.beside("encoder.line_error_file"),
    )
    return simulation, encoder


def _beside(path: str | None, source: str) -> str | None:
    """A path from the scenario file, resolved against its folder when relative."""
    if path is None or os.path.isabs(path) or source == "<dict>":
        return path
    return str(Path(source).parent / path)
