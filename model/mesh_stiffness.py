"""Time-varying mesh stiffness of the sun-planet and ring-planet meshes (Eqs. 12-13).

One tooth pair's stiffness (Eq. 12) is computed by the potential-energy method along its
engagement, as a function of the mesh position ``u`` [mesh cycles]: the contact's distance
from the operating pitch point along the line of action divided by the base pitch, increasing
as the contact travels from the driver's root to its tip (the sun drives the planet; in the
carrier frame the planet drives the ring). ``u = 0`` is the pitch point, contact runs from
``u = -approach`` (the driven gear's tip) to ``u = contact_ratio - approach`` (the driver's
tip), both from the actual tip radii and operating pressure angle.

The total mesh stiffness is the sum over the pairs in contact, ``k(u) = sum_n k_pair(u + n)``
(Eq. 13 generalised: one, two or three pairs as the contact ratio requires); it has period 1.
For Table 1 (centre distance 39 mm) the sun-planet contact ratio is 1.615 and the ring-planet
one 1.397.

Model choices (docs/validation.md section 3.1): external teeth are clamped at their root
circle, with a straight radial flank between the root and base circles (``root='base_circle'``
reproduces the paper's Eqs. 9-11 exactly); internal (ring) teeth use their own involute
section; the fillet-foundation compliance (Sainsot et al. 2004) is off by default, as in the
paper, and never applied to the ring.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from .fourier import FourierSeries, PiecewiseCurve
from .geometry import PlanetaryGearSet
from .parameters import SunToothFault
from .potential_energy import single_pair_stiffness
from .tooth_fault import fault_loss_profile
from .tooth_profile import MESHES, ROOT_CLAMPS, mesh_kinematics

__all__ = [
    "MESHES",
    "PairStiffness",
    "mesh_kinematics",
    "mesh_stiffness_per_planet",
    "pair_stiffness",
]

_SUMMARY_GRID = 4000


@dataclass(frozen=True, eq=False)
class PairStiffness:
    """Stiffness of one tooth pair of one mesh along its engagement.

    Attributes
    ----------
    mesh : {'sun_planet', 'ring_planet'}
        Which mesh.
    contact_ratio : float
        Length of the pair's engagement [mesh cycles].
    approach : float
        eps_a [mesh cycles]: contact from ``u = -approach`` to ``u = contact_ratio - approach``.
    u : ndarray
        Sample positions [mesh cycles], non-decreasing; a repeated value marks a jump of the
        stiffness (faulty pairs).
    stiffness : ndarray
        Single-pair stiffness at ``u`` [N/m].
    """

    mesh: str
    contact_ratio: float
    approach: float
    u: np.ndarray
    stiffness: np.ndarray
    _curve: PiecewiseCurve = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.mesh not in MESHES:
            raise ValueError(f"mesh={self.mesh!r} is not one of {MESHES}")
        curve = PiecewiseCurve(self.u, self.stiffness)
        start, end = curve.support
        if not (
            math.isclose(start, -self.approach, abs_tol=1e-9)
            and math.isclose(end - start, self.contact_ratio, abs_tol=1e-9)
        ):
            raise ValueError(
                f"samples span [{start:.6g}, {end:.6g}] but approach={self.approach!r} and "
                f"contact_ratio={self.contact_ratio!r}"
            )
        if np.any(curve.values < 0):
            raise ValueError("a pair stiffness cannot be negative")
        object.__setattr__(self, "u", curve.x)
        object.__setattr__(self, "stiffness", curve.values)
        object.__setattr__(self, "_curve", curve)

    @property
    def recess(self) -> float:
        """eps_r = contact_ratio - approach [mesh cycles]."""
        return self.contact_ratio - self.approach

    @property
    def curve(self) -> PiecewiseCurve:
        """The interpolated curve (cubic splines between jumps)."""
        return self._curve

    def __call__(self, u) -> np.ndarray:
        """Single-pair stiffness at ``u`` [N/m]; zero outside contact (numpy, vectorised)."""
        return self._curve(u)

    def mesh_total(self, u) -> np.ndarray:
        """Total mesh stiffness ``sum_n pair(u + n)`` [N/m], period 1 in ``u``."""
        u = np.asarray(u, dtype=float)
        start = -self.approach
        v = start + np.mod(u - start, 1.0)
        total = np.zeros(u.shape)
        for n in range(math.ceil(self.contact_ratio) + 1):
            total += self._curve(v + n)
        return total

    def fourier(self, n_harmonics: int) -> FourierSeries:
        """Fourier series of :meth:`mesh_total` over one mesh cycle (period 1) [N/m].

        The coefficients are integrated exactly over the pair's smooth segments, so the
        entry and exit jumps are where they are, not where a grid puts them. The fit error is
        measured on a uniform grid of 4000 points per mesh cycle.
        """
        series = FourierSeries.from_piecewise(self._curve, 1.0, n_harmonics)
        grid = (np.arange(_SUMMARY_GRID) + 0.5) / _SUMMARY_GRID
        return series.with_error(grid, self.mesh_total(grid))


@functools.lru_cache(maxsize=128)
def _pair_stiffness_cached(
    gearset, mesh, n_points, fillet_foundation, center_distance_change, fault, root, bore_ratio
) -> PairStiffness:
    kinematics = mesh_kinematics(gearset, mesh, center_distance_change)
    material = gearset.material
    options = {
        "root": root,
        "fillet_foundation": fillet_foundation,
        "bore_radius_ratio": bore_ratio,
    }
    u = np.linspace(-kinematics.approach, kinematics.recess, n_points)
    args = (material.youngs_modulus, material.poisson_ratio, gearset.face_width)
    healthy = single_pair_stiffness(kinematics, u, *args, **options)
    if fault is None:
        return PairStiffness(mesh, kinematics.contact_ratio, kinematics.approach, u, healthy)
    loss, profile = fault_loss_profile(
        gearset,
        fault,
        n_points=n_points,
        center_distance_change=center_distance_change,
        **options,
    )
    u, shape = profile.samples(n_points)
    k = single_pair_stiffness(kinematics, u, *args, **options) * (1.0 - loss * shape)
    k[np.abs(k) < 1e-9 * np.max(healthy)] = 0.0
    k = np.maximum(k, 0.0)
    carrying = np.flatnonzero(k > 0)
    if carrying.size == 0:
        raise ValueError(f"the faulty pair carries no load at all ({fault!r})")
    # trim the parts of the engagement the faulty pair has lost at either end
    first, last = carrying[0], carrying[-1]
    u, k = u[first : last + 1], k[first : last + 1]
    return PairStiffness(mesh, float(u[-1] - u[0]), float(-u[0]), u, k)


def pair_stiffness(
    gearset: PlanetaryGearSet,
    mesh: str,
    *,
    n_points: int = 201,
    fillet_foundation: bool = False,
    center_distance_change: float = 0.0,
    faulty_sun_tooth: SunToothFault | None = None,
    root: str = "root_circle",
    bore_radius_ratio: float = 0.5,
) -> PairStiffness:
    """Single-pair stiffness curve of one mesh (Eq. 12) [N/m].

    Parameters
    ----------
    gearset : PlanetaryGearSet
        The gear set (Table 1).
    mesh : {'sun_planet', 'ring_planet'}
        Which mesh.
    n_points : int
        Samples along the engagement (more for a faulty pair, which has several segments).
    fillet_foundation : bool
        Add the fillet-foundation compliance of the external teeth (Sainsot et al. 2004).
    center_distance_change : float
        Change of the operating centre distance of this pair [m] (geometric eccentricity):
        the operating pressure angle, pitch point, contact ratio and stiffness follow.
        ``u`` is measured from the new pitch point.
    faulty_sun_tooth : SunToothFault, optional
        Return the curve of the pair that carries the faulty sun tooth (sun-planet only):
        ``k_pair(u) (1 - stiffness_loss w(u))`` (:func:`.tooth_fault.fault_loss_profile`),
        trimmed to the part of the engagement where it still carries load.
    root : {'root_circle', 'base_circle'}
        Clamp of the external teeth; ``'base_circle'`` is the paper's Eqs. 9-11.
    bore_radius_ratio : float
        Bore over root radius of the external gears for the foundation term [-].

    Results are cached on the (hashable) arguments.
    """
    if isinstance(n_points, bool) or int(n_points) != n_points or n_points < 8:
        raise ValueError(f"n_points={n_points!r} must be an integer >= 8")
    if root not in ROOT_CLAMPS:
        raise ValueError(f"root={root!r} is not one of {ROOT_CLAMPS}")
    if not 0.0 < bore_radius_ratio < 1.0:
        raise ValueError(f"bore_radius_ratio={bore_radius_ratio!r} must be in (0, 1)")
    if faulty_sun_tooth is not None and mesh != "sun_planet":
        raise ValueError(f"a faulty sun tooth belongs to the sun_planet mesh, not {mesh!r}")
    return _pair_stiffness_cached(
        gearset,
        mesh,
        int(n_points),
        bool(fillet_foundation),
        float(center_distance_change),
        faulty_sun_tooth,
        root,
        float(bore_radius_ratio),
    )


def mesh_stiffness_per_planet(
    gearset: PlanetaryGearSet,
    mesh: str,
    carrier_angle,
    *,
    fault: SunToothFault | None = None,
    fillet_foundation: bool = False,
    n_points: int = 201,
) -> np.ndarray:
    """Mesh stiffness of every planet's ``mesh`` at carrier angles ``phi`` [N/m].

    Planet i's mesh sits at ``u_i = Z_r phi / (2 pi) + gamma_i``
    (:attr:`PlanetaryGearSet.sun_planet_phases`, :attr:`~PlanetaryGearSet.ring_planet_phases`).
    With a ``fault`` the pair carrying the faulty sun tooth (at
    :meth:`PlanetaryGearSet.faulty_tooth_pitch_position`, modulo Z_s) has its healthy curve
    replaced by the faulty one.

    Returns
    -------
    ndarray, shape (N, len(phi))
    """
    g = gearset
    phi = np.atleast_1d(np.asarray(carrier_angle, dtype=float))
    healthy = pair_stiffness(g, mesh, n_points=n_points, fillet_foundation=fillet_foundation)
    phases = g.sun_planet_phases if mesh == "sun_planet" else g.ring_planet_phases
    cycles = g.ring_teeth * phi / (2.0 * np.pi)
    out = np.empty((g.planets, phi.size))
    faulty = None
    if fault is not None and mesh == "sun_planet":
        faulty = pair_stiffness(
            g, mesh, n_points=n_points, fillet_foundation=fillet_foundation, faulty_sun_tooth=fault
        )
    zs = g.sun_teeth
    for i in range(g.planets):
        u = cycles + phases[i]
        out[i] = healthy.mesh_total(u)
        if faulty is not None:
            v = np.mod(u - g.faulty_tooth_pitch_position(fault.tooth, i) + zs / 2, zs) - zs / 2
            out[i] += faulty(v) - healthy(v)
    return out
