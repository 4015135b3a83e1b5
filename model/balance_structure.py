"""The linear structure every torque balance fills in (:class:`TorqueBalance`), and the
damping coefficients they share (Eq. 7)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["TorqueBalance"]


@dataclass(frozen=True)
class TorqueBalance:
    """Linear structure of the equations ``M q'' + C q' + K(t) q = f`` for one balance.

    Attributes
    ----------
    name : str
        'paper', 'classical' or 'pin_compliant'.
    dofs : tuple of str
        Names of the coordinates, e.g. ('sun', 'planet1', ..., 'ring', 'carrier').
    dof_units : tuple of str
        'rad' or 'm' for each coordinate.
    mass : ndarray (n, n)
        Inertia matrix [kg m^2, kg m, or kg m per row convention].
    sun_deflection, ring_deflection : ndarray (N, n)
        Rows g of each planet's sun and ring mesh.
    sun_force, ring_force : ndarray (N, n)
        Rows h distributing each mesh force into the equations.
    stiffness, damping : ndarray (n, n)
        Constant springs and dampers (shafts, supports, pins) [row units per rad or m].
    load_per_torque : ndarray (n,)
        Generalised load per unit load torque T_load [row units / N m].
    sun_planet_damping, ring_planet_damping : float
        Mesh damping coefficients per unit damping ratio (Eq. 7 over xi_m) [N s/m].
    symmetric : bool
        True when ``h = g`` for every mesh (a Lagrangian model).
    sun_line_angles : ndarray (N,)
        Angles ``beta_i = psi_i - alpha_sp`` at which the sun meshes' lines of action touch
        the sun's base circle, in the carrier frame [rad]: an offset sun's transmission error
        on line i is ``e sin(theta_rel + phase - beta_i)``
        (:meth:`planetias.model.dynamics.PlanetaryModel._sun_transmission_error`).
    shaft_stiffness : ndarray (n, n) or None
        The sun and carrier shafts' springs alone (part of ``stiffness``), when they are not
        simply its diagonal entries at 'sun' and 'carrier' (the translational-torsional
        model, whose planet bearings add to the carrier's diagonal).
    gyroscopic : ndarray (n, n) or None
        Skew matrix G of the rotating frame's Coriolis forces per unit carrier speed: the
        equations gain ``Omega_c G q'`` [kg, per row and coordinate unit].
    centripetal_stiffness : ndarray (n, n) or None
        Added to K per unit carrier speed squared (``-m`` on each translation) [kg].
    centrifugal_load : ndarray (n,) or None
        Generalised load per unit carrier speed squared (``m_p r_c`` on each planet's
        radial coordinate) [kg m].
    force_rows : bool
        The sun's and the carrier's equations are force balances (the paper's Eqs. 1 and 4:
        a row times the sun's base radius, or the carrier radius, is a torque), and the
        paper's Eq. 4 puts the output torque on the side of the carrier shaft's spring;
        False: torque rows, the output torque opposing the spring (classical balances).
    ring_force_sign : float
        Sign of the ring-planet mesh force as the equations define it against compression:
        -1 for the paper's Eq. 2, whose ring deflection is extension-positive [-].
    """

    name: str
    dofs: tuple[str, ...]
    dof_units: tuple[str, ...]
    mass: np.ndarray
    sun_deflection: np.ndarray
    ring_deflection: np.ndarray
    sun_force: np.ndarray
    ring_force: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    load_per_torque: np.ndarray
    sun_planet_damping: float
    ring_planet_damping: float
    symmetric: bool
    sun_line_angles: np.ndarray
    shaft_stiffness: np.ndarray | None = None
    gyroscopic: np.ndarray | None = None
    centripetal_stiffness: np.ndarray | None = None
    centrifugal_load: np.ndarray | None = None
    force_rows: bool = False
    ring_force_sign: float = 1.0

    @property
    def size(self) -> int:
        """Number of coordinates n."""
        return len(self.dofs)

    def index(self, dof: str) -> int:
        """Position of coordinate ``dof``."""
        try:
            return self.dofs.index(dof)
        except ValueError:
            raise ValueError(f"{dof=} is not one of {self.dofs}") from None

    def mesh_stiffness_matrix(self, sun_k, ring_k) -> np.ndarray:
        """``sum_i h_i k_i g_i^T`` for numeric stiffnesses of every mesh [row units]."""
        k = np.zeros((self.size, self.size))
        for i in range(self.sun_deflection.shape[0]):
            k += sun_k[i] * np.outer(self.sun_force[i], self.sun_deflection[i])
            k += ring_k[i] * np.outer(self.ring_force[i], self.ring_deflection[i])
        return k

    def mesh_damping_matrix(self, damping_ratio: float) -> np.ndarray:
        """``sum_i h_i c_i g_i^T`` with Eq. 7 coefficients at ``damping_ratio``."""
        n = self.sun_deflection.shape[0]
        return self.mesh_stiffness_matrix(
            [damping_ratio * self.sun_planet_damping] * n,
            [damping_ratio * self.ring_planet_damping] * n,
        )


def _shaft_damping(ratio: float, stiffness: float, inertia: float) -> float:
    """Eq. 6 with one end on a reference of infinite inertia: ``2 xi sqrt(k J)`` [N m s]."""
    if not math.isfinite(stiffness) or stiffness == 0.0:
        return 0.0
    return 2.0 * ratio * math.sqrt(stiffness * inertia)


def _mesh_damping_per_ratio(k_mean: float, j1: float, r1: float, j2: float, r2: float) -> float:
    """Eq. 7 over xi_m, with its typo corrected [N s/m].

    As printed, ``sqrt(k r1^2 J1 r2^2 J2 / (r1^2 J1 + r2^2 J2))`` is not a damping
    coefficient (its unit is kg m/s). The equivalent mass of a pair along its line of action
    is ``J1 J2 / (r1^2 J2 + r2^2 J1)``, so ``c_m = 2 xi sqrt(k_m J1 J2/(r1^2 J2 + r2^2 J1))``;
    a member of infinite inertia (a clamped ring) leaves ``J/r^2`` of the other.
    """
    if math.isinf(j2):
        mass = j1 / r1**2
    else:
        mass = j1 * j2 / (r1**2 * j2 + r2**2 * j1)
    return 2.0 * math.sqrt(k_mean * mass)
