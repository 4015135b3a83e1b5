"""The three torque balances of the planetary set as coupling matrices.

docs/tutorial-torque-balance.md teaches what differs between them.

Each balance is described by its degrees of freedom, a constant inertia matrix, and for every
mesh the *deflection vector* g (the mesh deflection along the line of action is ``g . q``
[m]) and the *force vector* h (the mesh force F [N] enters the equations as ``h F``). A
Lagrangian model has ``h = g``; the paper's Eqs. 1-4 do not, and that asymmetry is the
teaching point. Constant springs (shafts, planet pins) and the external loads complete it.

Coordinates are small angles about the nominal rigid rotation [rad] (and, for
``pin_compliant``, the planets' tangential displacements on their pins [m]).

Conventions
-----------
* ``paper``: Eqs. 1-4 as printed, each row a force equation (the torque equation divided by
  its radius), with the typo of Eq. 4 corrected (``r_b`` is ``r_p``). The radii are base
  radii, as the paper states below Eq. 1. Deflections: ``d_sp = r_s th_s + r_p th_p`` and
  ``d_rp = r_p th_p - r_r th_r``; the carrier does not enter them. The planet feels the
  carrier through ``k_pi r_c th_c`` (the "carrier tangential-force term"), the carrier feels
  ``sum(F_sp) + sum(k_rp (r_r th_r - r_p th_p))``. The external torques are those of the
  paper's right-hand sides: ``T_in/r_s`` on the sun, ``T_out/r_c`` on the carrier with
  ``T_in = T_load/n`` (Eq. 15) and ``T_out = T_load``; with that sign the static mesh forces
  are compressive. The carrier's inertia is J_c alone.
* ``classical``: the Lin-Parker purely torsional model with absolute planet rotations:
  ``d_sp = r_bs th_s + r_bp th_p - r_c cos(a_sp) th_c``,
  ``d_rp = r_br th_r - r_bp th_p - r_c cos(a_rp) th_c``; torque rows; the carrier carries the
  orbiting planets, ``J_c + N m_p r_c^2``; loads ``T_load/n`` on the sun, ``-T_load`` on the
  carrier.
* ``pin_compliant``: ``classical`` plus a tangential displacement y_i of each planet centre on
  its pin (stiffness k_pi): the planet centre moves by ``r_c th_c + y_i`` and the mesh
  deflections by ``-cos(a) (r_c th_c + y_i)``; the pin force ``k_pi y_i`` drives the carrier.
  Its inertia matrix couples ``th_c`` and ``y_i`` through ``m_p r_c``. As k_pi grows it tends
  to ``classical``; undamped with constant stiffness it conserves energy.

In every balance the sun's shaft ties it to the motor turning at the commanded speed, the
ring's support ties it to the housing (``inf``: its DOF is removed) and the carrier's shaft
ties it to the load's shaft end turning at the nominal output speed (Eq. 5 stiffnesses), or,
with ``ShaftSupports.brake_inertia``, to a brake disc held by the load torque
(:mod:`planetias.model.brake`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .parameters import PlanetaryModelParameters

__all__ = ["TorqueBalance", "assemble_torque_balance"]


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


def assemble_torque_balance(
    params: PlanetaryModelParameters, mean_sun_k: float, mean_ring_k: float
) -> TorqueBalance:
    """Build the coupling structure of ``params.options.torque_balance``.

    With ``params.options.dofs == 'translational_torsional'`` the structure is Lin and
    Parker's translational-torsional model instead
    (:func:`planetias.model.translational.assemble_translational`).

    Parameters
    ----------
    params : PlanetaryModelParameters
        Gear set, shafts, damping and options.
    mean_sun_k, mean_ring_k : float
        Mean mesh stiffnesses [N/m], for the mesh damping of Eq. 7.
    """
    if params.options.dofs == "translational_torsional":
        from .translational import assemble_translational, lumped_set

        balance = assemble_translational(params, mean_sun_k, mean_ring_k)
        if params.shafts.brake_inertia is None:
            return balance
        from .brake import with_brake

        return with_brake(balance, params, lumped_set(params).torsional_damping[2])
    variant = params.options.torque_balance
    g = params.gearset
    n_p = g.planets
    ring_clamped = params.shafts.ring.clamped
    dofs = ["sun", *[f"planet{i + 1}" for i in range(n_p)]]
    if not ring_clamped:
        dofs.append("ring")
    dofs.append("carrier")
    if variant == "pin_compliant":
        dofs += [f"pin{i + 1}" for i in range(n_p)]
    units = tuple("m" if d.startswith("pin") else "rad" for d in dofs)
    n = len(dofs)
    S, C = 0, dofs.index("carrier")
    R = None if ring_clamped else dofs.index("ring")
    P = [1 + i for i in range(n_p)]
    Y = [dofs.index(f"pin{i + 1}") for i in range(n_p)] if variant == "pin_compliant" else []

    js, jp, jr, jc = g.inertias
    rs, rp, rr = g.sun.base_radius, g.planet.base_radius, g.ring.base_radius
    rc = g.center_distance
    mp = g.planet_mass
    arm_s = rc * math.cos(g.sun_planet_operating_pressure_angle)
    arm_r = rc * math.cos(g.ring_planet_operating_pressure_angle)
    ratio = 1.0 + g.ring_teeth / g.sun_teeth

    sh = params.shafts
    xi = params.damping
    k_st, k_rt, k_ct = sh.sun.stiffness, sh.ring.stiffness, sh.carrier.stiffness
    c_st = _shaft_damping(xi.torsional, k_st, js)
    c_rt = _shaft_damping(xi.torsional, k_rt, jr)
    jc_total = jc if variant == "paper" else jc + n_p * mp * rc**2
    c_ct = _shaft_damping(xi.torsional, k_ct, jc_total)
    k_pin = [sh.pin_stiffness(i) for i in range(n_p)]
    c_pin = [2.0 * xi.planet_pin * math.sqrt(k * mp) for k in k_pin]

    mass = np.zeros((n, n))
    stiff = np.zeros((n, n))
    damp = np.zeros((n, n))
    load = np.zeros(n)
    gs, gr = np.zeros((n_p, n)), np.zeros((n_p, n))
    hs, hr = np.zeros((n_p, n)), np.zeros((n_p, n))

    if variant == "paper":
        mass[S, S], mass[C, C] = js / rs, jc / rc
        for p in P:
            mass[p, p] = jp / rp
        stiff[S, S], stiff[C, C] = k_st / rs, k_ct / rc
        damp[S, S], damp[C, C] = c_st / rs, c_ct / rc
        if R is not None:
            mass[R, R] = jr / rr
            stiff[R, R], damp[R, R] = k_rt / rr, c_rt / rr
        for i, p in enumerate(P):
            gs[i, S], gs[i, p] = rs, rp
            hs[i, S], hs[i, p], hs[i, C] = 1.0, 1.0, 1.0
            gr[i, p] = rp
            hr[i, p], hr[i, C] = 1.0, -1.0
            if R is not None:
                gr[i, R] = -rr
                hr[i, R] = -1.0
            stiff[p, C] += k_pin[i] * rc
            damp[p, C] += c_pin[i] * rc
        load[S] = (1.0 / ratio) / rs
        load[C] = 1.0 / rc
    else:
        mass[S, S], mass[C, C] = js, jc_total
        for p in P:
            mass[p, p] = jp
        stiff[S, S], stiff[C, C] = k_st, k_ct
        damp[S, S], damp[C, C] = c_st, c_ct
        if R is not None:
            mass[R, R] = jr
            stiff[R, R], damp[R, R] = k_rt, c_rt
        for i, p in enumerate(P):
            gs[i, S], gs[i, p], gs[i, C] = rs, rp, -arm_s
            gr[i, p], gr[i, C] = -rp, -arm_r
            if R is not None:
                gr[i, R] = rr
        if variant == "pin_compliant":
            for i, y in enumerate(Y):
                gs[i, y] = -math.cos(g.sun_planet_operating_pressure_angle)
                gr[i, y] = -math.cos(g.ring_planet_operating_pressure_angle)
                mass[y, y] = mp
                mass[C, y] = mass[y, C] = mp * rc
                stiff[y, y] = k_pin[i]
                damp[y, y] = c_pin[i]
        hs, hr = gs.copy(), gr.copy()
        load[S] = 1.0 / ratio
        load[C] = -1.0

    j_ring = math.inf if R is None else jr
    c_sun = _mesh_damping_per_ratio(mean_sun_k, jp, rp, js, rs)
    c_ring = _mesh_damping_per_ratio(mean_ring_k, jp, rp, j_ring, rr)
    paper = variant == "paper"
    balance = TorqueBalance(
        name=variant,
        force_rows=paper,
        ring_force_sign=-1.0 if paper else 1.0,
        dofs=tuple(dofs),
        dof_units=units,
        mass=mass,
        sun_deflection=gs,
        ring_deflection=gr,
        sun_force=hs,
        ring_force=hr,
        stiffness=stiff,
        damping=damp,
        load_per_torque=load,
        sun_planet_damping=c_sun,
        ring_planet_damping=c_ring,
        symmetric=variant != "paper",
        sun_line_angles=np.asarray(g.planet_angles) - g.sun_planet_operating_pressure_angle,
    )
    if params.shafts.brake_inertia is None:
        return balance
    from .brake import with_brake

    return with_brake(balance, params, c_ct)
