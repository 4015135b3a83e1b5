"""What can be estimated: every unknown's unit, scale and bounds, in one table.

An unknown ``u`` is carried by the solver as ``theta = (u - reference) / scale``, O(1) over its
plausible range; the bounds are physical (SI, as everything inside). The table is the only
place that says what an unknown's unit, scale and range are: the problem, the reports and the
face read it from here.

=========================  ==========  ===================  ================================
unknown                    unit        scale                bounds
=========================  ==========  ===================  ================================
``stiffness_loss``         -           1                    [0, 1]
``ring_fault_loss``        -           1                    [0, 1]
``planet_fault_loss``      -           1                    [0, 1]
``eccentricity_a, _b``     -           1                    [-0.9, 0.9] each (Eq. 14's depth)
``eccentricity_offset_a, _b``  m       1e-6 (1 um)          [-500, 500] um each
``input_speed``            rad/s       1e-3 of it           [0.5, 1.5] x reference
``load_torque``            N m         0.1 of it            [0, 10] x reference
``mesh_damping_ratio``     -           0.05                 [0.001, 0.3]
``mesh_stiffness_factor``  -           0.01                 [0.5, 2]
``encoder_offset``         rad         one line             +- half a mesh cycle
``ias_offset``             rad/s       1e-3                 none
=========================  ==========  ===================  ================================

The last two are not parameters of the model: ``encoder_offset`` is the angle of the
encoder's line 0 from the model's zero (sun tooth 0 at planet 0's pitch point);
``ias_offset`` is added to every predicted IAS sample (a biased clock or speed reference).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetias.model.dynamics import PARAMETER_NAMES

__all__ = [
    "CONDITION_UNKNOWNS",
    "DEFAULT_NUISANCE",
    "FAULT_LOSSES",
    "MAX_ECCENTRICITY",
    "MAX_OFFSET",
    "NUISANCE_UNKNOWNS",
    "OFFSET_UNKNOWNS",
    "UNITS",
    "EstimationProblem",
    "Unknown",
    "bounds_of",
    "fault_loss_of",
]

CONDITION_UNKNOWNS = ("stiffness_loss", "eccentricity_a", "eccentricity_b")
"""Eq. 14's eccentricity and the fault's loss (the tooth is discrete: fixed in each fit)."""

FAULT_LOSSES = {
    "sun": "stiffness_loss",
    "ring": "ring_fault_loss",
    "planet": "planet_fault_loss",
}
"""The loss unknown of a fault on each gear the candidates fit."""


def fault_loss_of(names):
    """The fault loss among ``names`` (:data:`FAULT_LOSSES`; None: no fault)."""
    return next((n for n in FAULT_LOSSES.values() if n in names), None)


OFFSET_UNKNOWNS = ("eccentricity_offset_a", "eccentricity_offset_b")
"""The sun offset's transmission error ``e (cos, sin)(phase)`` [m]."""

NUISANCE_UNKNOWNS = (
    "input_speed",
    "load_torque",
    "mesh_damping_ratio",
    "mesh_stiffness_factor",
    "encoder_offset",
    "ias_offset",
)
"""The operating point, the measurement, and what the scenario may get a little wrong
(``mesh_stiffness_factor``: face width, modulus, body compliance)."""

DEFAULT_NUISANCE = NUISANCE_UNKNOWNS[:5]
"""Estimated unless told otherwise (``ias_offset`` is nearly collinear with ``input_speed``:
add it only for a recording with a biased time base)."""

MAX_ECCENTRICITY = 0.9
"""Bound on each component of Eq. 14's depth (a, b) [-]."""

MAX_OFFSET = 500e-6
"""Bound on each component of the sun's offset [m]."""

UNITS = {
    "stiffness_loss": "-",
    "ring_fault_loss": "-",
    "planet_fault_loss": "-",
    "eccentricity_a": "-",
    "eccentricity_b": "-",
    "eccentricity_offset_a": "m",
    "eccentricity_offset_b": "m",
    "input_speed": "rad/s",
    "load_torque": "N m",
    "mesh_damping_ratio": "-",
    "mesh_stiffness_factor": "-",
    "encoder_offset": "rad",
    "ias_offset": "rad/s",
}
"""SI unit of every unknown."""


def bounds_of(name: str, reference: float, line: float, mesh_cycle: float) -> tuple:
    """Physical bounds of an unknown [SI]: ``(lower, upper)``.

    ``reference`` is the unknown's reference value, ``line`` the encoder's line angle and
    ``mesh_cycle`` the carrier angle of one mesh cycle [rad].
    """
    if name in FAULT_LOSSES.values():
        return 0.0, 1.0
    if name in ("eccentricity_a", "eccentricity_b"):
        return -MAX_ECCENTRICITY, MAX_ECCENTRICITY
    if name in OFFSET_UNKNOWNS:
        return -MAX_OFFSET, MAX_OFFSET
    if name == "input_speed":
        return 0.5 * reference, 1.5 * reference
    if name == "load_torque":
        return 0.0, 10.0 * max(reference, 1e-6)
    if name == "mesh_damping_ratio":
        return 1e-3, 0.3
    if name == "mesh_stiffness_factor":
        return 0.5, 2.0
    if name == "encoder_offset":
        return -0.5 * mesh_cycle, 0.5 * mesh_cycle
    if name == "ias_offset":
        return -math.inf, math.inf
    raise ValueError(f"unknown {name!r} is not one of {tuple(UNITS)}")


def _scale(name: str, reference: float, line: float) -> float:
    if name in OFFSET_UNKNOWNS:
        return 1e-6
    if name == "input_speed":
        return 1e-3 * reference
    if name == "load_torque":
        return 0.1 * max(reference, 1e-6)
    if name == "mesh_damping_ratio":
        return 0.05
    if name == "mesh_stiffness_factor":
        return 0.01
    if name == "encoder_offset":
        return line
    if name == "ias_offset":
        return 1e-3
    return 1.0


@dataclass(frozen=True)
class Unknown:
    """One estimated quantity: ``value = reference + scale * theta``.

    Attributes
    ----------
    name : str
    reference, scale : float
        Offset and scale of the O(1) variable [unit].
    lower, upper : float
        Physical bounds [unit].
    unit : str
    """

    name: str
    reference: float
    scale: float
    lower: float
    upper: float
    unit: str

    def value(self, theta: float) -> float:
        """Physical value of the O(1) variable."""
        return self.reference + self.scale * float(theta)

    def theta(self, value: float) -> float:
        """O(1) variable of a physical value."""
        return (float(value) - self.reference) / self.scale


class EstimationProblem:
    """Which quantities are estimated for one fit, and everything else fixed.

    Parameters
    ----------
    model : PlanetaryModel
        The symbolic model, built without a condition.
    ppr : int
        Encoder lines per revolution [-].
    unknowns : sequence of str
        Names of the estimated quantities (:data:`UNITS`).
    reference : dict
        Physical values of everything (every model parameter, ``encoder_offset``,
        ``ias_offset``): the start of the estimated ones and the value of the rest.
    """

    def __init__(self, model, ppr: int, unknowns, reference: dict):
        names = tuple(unknowns)
        for name in names:
            if name not in UNITS:
                raise ValueError(f"unknown {name!r} is not one of {tuple(UNITS)}")
        if len(set(names)) != len(names):
            raise ValueError(f"unknowns {names} repeat a name")
        for pair in (("eccentricity_a", "eccentricity_b"), OFFSET_UNKNOWNS):
            if (pair[0] in names) != (pair[1] in names):
                raise ValueError(f"{pair} are estimated together")
        missing = [
            n for n in (*PARAMETER_NAMES, "encoder_offset", "ias_offset") if n not in reference
        ]
        if missing:
            raise ValueError(f"reference values missing for {missing}")
        self.model = model
        self.names = names
        self.reference = {k: float(v) for k, v in reference.items()}
        g = model.params.gearset
        line = 2.0 * math.pi / int(ppr)
        mesh_cycle = 2.0 * math.pi / g.ring_teeth
        self.unknowns = tuple(
            Unknown(
                name,
                self.reference[name],
                _scale(name, self.reference[name], line),
                *bounds_of(name, self.reference[name], line, mesh_cycle),
                UNITS[name],
            )
            for name in names
        )

    @property
    def size(self) -> int:
        """Number of unknowns."""
        return len(self.names)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Box bounds on theta."""
        lower = np.array(
            [u.theta(u.lower) if math.isfinite(u.lower) else -np.inf for u in self.unknowns]
        )
        upper = np.array(
            [u.theta(u.upper) if math.isfinite(u.upper) else np.inf for u in self.unknowns]
        )
        return lower, upper

    def theta_of(self, values: dict) -> np.ndarray:
        """theta of physical values (missing names take the reference), inside the bounds."""
        theta = np.array(
            [u.theta(values.get(u.name, self.reference[u.name])) for u in self.unknowns]
        )
        lower, upper = self.bounds()
        return np.clip(theta, lower, upper)

    def values(self, theta) -> dict:
        """Every physical value (estimated and fixed) at theta."""
        out = dict(self.reference)
        for u, t in zip(self.unknowns, np.asarray(theta, dtype=float), strict=True):
            out[u.name] = u.value(t)
        return out

    def model_parameters(self, theta) -> tuple[np.ndarray, float, float]:
        """``(p, encoder_offset, ias_offset)``: the model's parameter vector and the rest."""
        v = self.values(theta)
        return np.array([v[n] for n in PARAMETER_NAMES]), v["encoder_offset"], v["ias_offset"]

    def scales(self) -> np.ndarray:
        """Scale of each unknown [unit / theta]."""
        return np.array([u.scale for u in self.unknowns])
