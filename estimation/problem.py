"""The estimation problem: unknowns, their scaling to O(1), bounds, and residual weights.

This module says *what* is estimated, not how (the solvers are in :mod:`.solve`, the
predictions in :mod:`.periodic_fit` and :mod:`.multiple_shooting`). An unknown ``u`` is
carried by the solver as ``theta = (u - reference) / scale``, O(1) over its plausible range:

======================  ==================  ===================  ==========================
unknown                 reference           scale                bounds (physical)
======================  ==================  ===================  ==========================
``stiffness_loss``      0                   1                    [0, 1]
``eccentricity_a, _b``  0                   1                    \\|(a, b)\\| <= 0.9
``fault_tooth``         0                   1 tooth              none (real-valued)
``eccentricity_offset_a, _b`` 0             1 um                 +- 500 um each
``input_speed``         from the mean IAS   1e-3 of it [rad/s]   [0.5, 1.5] x reference
``load_torque``         the scenario's      0.1 of it [N m]      [0, 10] x reference
``mesh_damping_ratio``  0                   0.05                 [0.001, 0.3]
``mesh_stiffness_factor`` 1                 0.01                 [0.5, 2]
``encoder_offset``      0                   one line [rad]       +- half a mesh cycle
``ias_offset``          0                   1e-3 [rad/s]         none
======================  ==================  ===================  ==========================

The last two are not parameters of the model: ``encoder_offset`` is the angle of the
encoder's line 0 from the model's zero (sun tooth 0 at planet 0's pitch point), a rotation of
the whole record; ``ias_offset`` is added to every predicted IAS sample (a biased clock or
speed reference).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetias.model.dynamics import PARAMETER_NAMES

__all__ = [
    "CANDIDATES",
    "CONDITION_UNKNOWNS",
    "DEFAULT_NUISANCE",
    "MAX_ECCENTRICITY",
    "MAX_OFFSET_UM",
    "NUISANCE_UNKNOWNS",
    "OFFSET_UNKNOWNS",
    "EstimationProblem",
    "Unknown",
]

CONDITION_UNKNOWNS = ("stiffness_loss", "eccentricity_a", "eccentricity_b", "fault_tooth")
"""Unknowns that describe the gearbox's condition."""

OFFSET_UNKNOWNS = ("eccentricity_offset_a", "eccentricity_offset_b")
"""The sun offset's transmission error e (cos, sin)(phase) [um]: a condition too, estimated
on request (the four candidates of :data:`CANDIDATES` use Eq. 14's modulation)."""

NUISANCE_UNKNOWNS = (
    "input_speed",
    "load_torque",
    "mesh_damping_ratio",
    "mesh_stiffness_factor",
    "encoder_offset",
    "ias_offset",
)
"""Unknowns that describe the operating point, the measurement, and what the scenario may
get a little wrong (``mesh_stiffness_factor``: face width, modulus, body compliance)."""

DEFAULT_NUISANCE = (
    "input_speed",
    "load_torque",
    "mesh_damping_ratio",
    "mesh_stiffness_factor",
    "encoder_offset",
)
"""Nuisance unknowns estimated unless told otherwise (``ias_offset`` is nearly collinear
with ``input_speed``: add it only for a recording with a biased time base). The stiffness
factor is there because a scenario's face width or modulus a little off otherwise shows as a
condition: a 30 mm gearbox fitted with a 20 mm scenario read "healthy, very strong
evidence" at a load of 33 N m for 75 (issue 9, measured at commit 86b6d51)."""

CANDIDATES = {
    "healthy": (),
    "localized fault": ("stiffness_loss", "fault_tooth"),
    "eccentricity": ("eccentricity_a", "eccentricity_b"),
    "both": CONDITION_UNKNOWNS,
}
"""Condition unknowns of each candidate model (model selection compares these four)."""

MAX_ECCENTRICITY = 0.9
"""Bound on the modulation depth ``|(a, b)|`` [-]."""

MAX_OFFSET_UM = 500.0
"""Bound on each component of the sun's offset [um]."""

UNITS = {
    "stiffness_loss": "-",
    "eccentricity_a": "-",
    "eccentricity_b": "-",
    "fault_tooth": "tooth",
    "eccentricity_offset_a": "um",
    "eccentricity_offset_b": "um",
    "input_speed": "rad/s",
    "load_torque": "N m",
    "mesh_damping_ratio": "-",
    "mesh_stiffness_factor": "-",
    "encoder_offset": "rad",
    "ias_offset": "rad/s",
}


@dataclass(frozen=True)
class Unknown:
    """One estimated quantity: ``value = reference + scale * theta``.

    Attributes
    ----------
    name : str
        One of :data:`CONDITION_UNKNOWNS`, :data:`OFFSET_UNKNOWNS` or :data:`NUISANCE_UNKNOWNS`.
    reference, scale : float
        Offset and scale of the O(1) variable [unit of the value].
    lower, upper : float
        Physical bounds [unit] (``-inf``/``inf`` for none).
    step : float
        Finite-difference step in theta [-].
    unit : str
        Unit of the value.
    """

    name: str
    reference: float
    scale: float
    lower: float
    upper: float
    step: float
    unit: str

    def __post_init__(self) -> None:
        if not (math.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"{self.name}: scale={self.scale!r} must be > 0")
        if not self.lower < self.upper:
            raise ValueError(f"{self.name}: bounds [{self.lower}, {self.upper}] are empty")

    def value(self, theta: float) -> float:
        """Physical value of the O(1) variable."""
        return self.reference + self.scale * float(theta)

    def theta(self, value: float) -> float:
        """O(1) variable of a physical value."""
        return (float(value) - self.reference) / self.scale


class EstimationProblem:
    """Which quantities are estimated for one candidate model, and everything else fixed.

    Parameters
    ----------
    model : PlanetaryModel
        The symbolic model, built without a condition (the recording decides it).
    ppr : int
        Encoder lines per revolution [-].
    unknowns : sequence of str
        Names of the estimated quantities.
    reference : dict
        Physical values of everything (the model parameters, ``encoder_offset``,
        ``ias_offset``): the starting point of the estimated ones and the value of the rest.

    Notes
    -----
    The residual of an IAS sample is ``(predicted - measured) / residual_scale``, the scale
    being the recording's noise rms, so that half the squared norm is about half the number of
    samples at the optimum.
    """

    def __init__(self, model, ppr: int, unknowns, reference: dict):
        names = tuple(unknowns)
        allowed = CONDITION_UNKNOWNS + OFFSET_UNKNOWNS + NUISANCE_UNKNOWNS
        for name in names:
            if name not in allowed:
                raise ValueError(f"unknown {name!r} is not one of {allowed}")
        if len(set(names)) != len(names):
            raise ValueError(f"unknowns {names} repeat a name")
        if ("eccentricity_a" in names) != ("eccentricity_b" in names):
            raise ValueError("eccentricity_a and eccentricity_b are estimated together")
        if len(set(OFFSET_UNKNOWNS) & set(names)) == 1:
            raise ValueError(f"{OFFSET_UNKNOWNS} are estimated together")
        missing = [
            n for n in (*PARAMETER_NAMES, "encoder_offset", "ias_offset") if n not in reference
        ]
        if missing:
            raise ValueError(f"reference values missing for {missing}")
        self.model = model
        self.ppr = int(ppr)
        self.names = names
        self.reference = {k: float(v) for k, v in reference.items()}
        self.unknowns = tuple(self._unknown(name) for name in names)

    # -- the unknowns ------------------------------------------------------------------------
    def _unknown(self, name: str) -> Unknown:
        ref = self.reference
        line = 2.0 * math.pi / self.ppr
        g = self.model.params.gearset
        if name == "stiffness_loss":
            return Unknown(name, 0.0, 1.0, 0.0, 1.0, 1e-3, "-")
        if name in ("eccentricity_a", "eccentricity_b"):
            return Unknown(name, 0.0, 1.0, -MAX_ECCENTRICITY, MAX_ECCENTRICITY, 1e-3, "-")
        if name == "fault_tooth":
            return Unknown(name, 0.0, 1.0, -math.inf, math.inf, 1e-3, "tooth")
        if name in OFFSET_UNKNOWNS:
            return Unknown(name, 0.0, 1.0, -MAX_OFFSET_UM, MAX_OFFSET_UM, 1e-2, "um")
        if name == "input_speed":
            speed = ref["input_speed"]
            return Unknown(name, speed, 1e-3 * speed, 0.5 * speed, 1.5 * speed, 1e-2, "rad/s")
        if name == "load_torque":
            load = max(ref["load_torque"], 1e-6)
            return Unknown(name, load, 0.1 * load, 0.0, 10.0 * load, 1e-2, "N m")
        if name == "mesh_damping_ratio":
            return Unknown(name, 0.0, 0.05, 1e-3, 0.3, 1e-2, "-")
        if name == "mesh_stiffness_factor":
            factor = ref.get(name, 1.0)
            return Unknown(name, factor, 0.01, 0.5, 2.0, 1e-2, "-")
        if name == "encoder_offset":
            half_mesh = math.pi / g.ring_teeth
            return Unknown(name, 0.0, line, -half_mesh, half_mesh, 1e-2, "rad")
        return Unknown(name, 0.0, 1e-3, -math.inf, math.inf, 1.0, "rad/s")  # ias_offset

    @property
    def size(self) -> int:
        """Number of unknowns."""
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of an unknown in theta."""
        return self.names.index(name)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Box bounds on theta (the eccentricity's disc is enforced by :meth:`project`)."""
        lower = np.array(
            [u.theta(u.lower) if math.isfinite(u.lower) else -np.inf for u in self.unknowns]
        )
        upper = np.array(
            [u.theta(u.upper) if math.isfinite(u.upper) else np.inf for u in self.unknowns]
        )
        return lower, upper

    def project(self, theta: np.ndarray) -> np.ndarray:
        """Clip theta into the bounds, the eccentricity radially into its disc."""
        lower, upper = self.bounds()
        out = np.clip(np.asarray(theta, dtype=float), lower, upper)
        if "eccentricity_a" in self.names:
            i, j = self.index("eccentricity_a"), self.index("eccentricity_b")
            a, b = self.unknowns[i].value(out[i]), self.unknowns[j].value(out[j])
            depth = math.hypot(a, b)
            if depth > MAX_ECCENTRICITY:
                shrink = MAX_ECCENTRICITY / depth
                out[i] = self.unknowns[i].theta(a * shrink)
                out[j] = self.unknowns[j].theta(b * shrink)
        return out

    def steps(self) -> np.ndarray:
        """Finite-difference steps in theta."""
        return np.array([u.step for u in self.unknowns])

    # -- conversions -------------------------------------------------------------------------
    def theta_of(self, values: dict) -> np.ndarray:
        """theta of physical values (missing names take the reference)."""
        return np.array(
            [u.theta(values.get(u.name, self.reference[u.name])) for u in self.unknowns]
        )

    def values(self, theta) -> dict:
        """Every physical value (estimated and fixed) at theta."""
        out = dict(self.reference)
        for u, t in zip(self.unknowns, np.asarray(theta, dtype=float), strict=True):
            out[u.name] = u.value(t)
        return out

    def model_parameters(self, theta) -> tuple[np.ndarray, float, float]:
        """``(p, encoder_offset, ias_offset)``: the model's parameter vector and the rest."""
        v = self.values(theta)
        p = np.array([v[name] for name in PARAMETER_NAMES])
        return p, v["encoder_offset"], v["ias_offset"]

    def scales(self) -> np.ndarray:
        """Scale of each unknown [unit / theta]."""
        return np.array([u.scale for u in self.unknowns])
