"""Lin and Parker's translational-torsional planetary model as a coupling structure.

Lin and Parker (1999, "Analytical characterization of the unique properties of planetary
gear free vibration", J. Vib. Acoust. 121:316-321) let every body of the set move in its
plane: the sun, ring and carrier translate on their bearings and rotate; each planet moves
radially and tangentially on its bearing in the carrier and rotates. That is 3 (N + 3)
coordinates, written in a frame that turns with the carrier at the constant nominal speed
``Omega_c``. In that frame every mesh's line of action keeps its direction, so the mesh
deflections are constant vectors g (``delta = g . q``) as in the torsional balances of
:mod:`planetias.model.torque_balance`, and the same :class:`TorqueBalance` structure carries
the model: the time-varying mesh stiffness, fault and eccentricity of
:mod:`planetias.model.excitation` enter unchanged.

Coordinates
-----------
``sun_x, sun_y, sun, ring_x, ring_y, ring, carrier_x, carrier_y, carrier`` and, for planet
i, ``planet{i}_radial, planet{i}_tangential, planet{i}``. Translations [m] are in the
rotating carrier frame (x towards planet 1 at ``psi_1 = 0``); the planets' radial and
tangential displacements are absolute in that frame (not relative to the carrier), along
``e_r(psi_i)`` and ``e_t(psi_i)``. Rotations [rad] are small angles about the nominal rigid
rotation, positive in the sense of the sun's drive, so ``carrier`` is the carrier's rotation
that the encoder measures and the rest of the code finds it by that name. A member whose
support is rigid (``math.inf``) loses the coordinates it holds: a rigid ring support removes
``ring``, a rigid bearing the two translations.

Geometry (derived here from the involute geometry, not copied)
-------------------------------------------------------------
The sun-planet line of action of planet i touches the sun's base circle at the carrier-frame
angle ``psi_i - alpha_sp`` and runs along ``d_s = e_t(psi_i - alpha_sp)``; the ring-planet
line touches the ring's base circle at ``psi_i + alpha_rp`` and runs along
``d_r = e_t(psi_i + alpha_rp)`` (``alpha`` the operating pressure angles). Projecting each
body's motion at the contact point on the line, compression positive:

``delta_s = d_s . (x_s, y_s) + r_bs th_s - zeta_i sin(alpha_sp) - eta_i cos(alpha_sp) + r_bp th_i``

``delta_r = d_r . (x_r, y_r) + r_br th_r + zeta_i sin(alpha_rp) - eta_i cos(alpha_rp) - r_bp th_i``

Both vanish for a rigid translation of the whole set, and for a rigid rotation (every angle
``eps``, ``eta_i = r_c eps``) because ``r_c cos(alpha_sp) = r_bs + r_bp`` and
``r_c cos(alpha_rp) = r_br - r_bp``; with the planet bearings rigid (``eta_i = r_c th_c``,
``zeta_i = 0``) and the central members held they are the ``classical`` balance's
deflections. Planet i's bearing (stiffness k_p,i in both directions, each planet its own
on an asymmetric carrier: ``model.planet_pin_stiffnesses_N_per_m``) deflects by
``zeta_i - (x_c cos psi_i + y_c sin psi_i)`` radially and by
``eta_i - (-x_c sin psi_i + y_c cos psi_i + r_c th_c)`` tangentially; its force drives the
carrier, as in ``pin_compliant``. The inertia matrix is diagonal: masses on translations,
polar moments on rotations (the carrier's own J_c: the planets' masses ride on their own
coordinates). Loads, shafts and the ring's torsional support are those of ``classical``.

Rotating-frame terms
--------------------
In the carrier frame a translating body of mass m feels Coriolis forces ``2 m Omega_c`` and a
centripetal softening ``m Omega_c^2`` on each translation, and each planet a constant
centrifugal force ``m_p r_c Omega_c^2`` (Lin and Parker's G and K_Omega). They are an option,
off by default, for two reasons. They are small at gearbox speeds: on the paper's set at
900 r/min (``Omega_c`` = 18.8 rad/s, planet bearings 1e8 N/m, measured) they move the lowest
rotational mode by 1.3e-6, split the translational pairs by up to 0.7 %, shift the planets
0.04 um outwards, and change the carrier IAS by 9.8e-6 rad/s, 3e-4 of its peak-to-peak. And
they make the matrices depend on the speed (an identified parameter) and the undamped modes
those of a gyroscopic, no longer a symmetric, pencil. With ``gyroscopic=True`` they are kept
exactly (``Omega_c`` is the model's symbolic carrier speed).

Eccentricity
------------
A geometric sun eccentricity (offset e at phase ``phase`` in the sun's frame, carrier-frame
direction ``theta_rel + phase``) moves the sun's flank on line i by the offset's projection
on ``d_s``: a transmission error ``e sin(theta_rel + phase - psi_i + alpha_sp)`` added to
``delta_s`` (:attr:`TorqueBalance.sun_line_angles`), besides the stiffness change of the
centre distance that the excitation already carries. The sun's translations then carry its
orbit: a floating sun follows its offset without loading the meshes. The modulation model of
Eq. 14 is a stiffness modulation only, as in the torsional model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .balance_structure import TorqueBalance, _mesh_damping_per_ratio, _shaft_damping
from .parameters import PlanetaryModelParameters

__all__ = ["LumpedPlanetarySet", "assemble_translational", "lumped_set", "translational_dofs"]

_MEMBERS = ("sun", "ring", "carrier")


@dataclass(frozen=True)
class LumpedPlanetarySet:
    """Lumped parameters of the translational-torsional model, in SI.

    Attributes
    ----------
    planet_angles : tuple of float
        psi_i of the planets in the carrier frame [rad].
    masses : tuple of float
        (sun, planet, ring, carrier) masses [kg].
    inertias : tuple of float
        (sun, planet, ring, carrier) polar moments [kg m^2]; the carrier's without planets.
    base_radii : tuple of float
        (sun, planet, ring) base radii [m].
    carrier_radius : float
        r_c [m].
    pressure_angles : tuple of float
        Operating pressure angles (sun-planet, ring-planet) [rad].
    torsional_stiffness : tuple of float
        (sun, ring, carrier) torsional shaft or support stiffness [N m/rad]; 0 free,
        ``inf`` removes the rotation.
    bearing_stiffness : tuple of float
        (sun, ring, carrier, planet) bearing stiffness [N/m]; ``inf`` removes the central
        member's translations (not allowed for the planets).
    torsional_damping : tuple of float
        (sun, ring, carrier) torsional dampers [N m s/rad].
    bearing_damping : tuple of float
        (sun, ring, carrier, planet) bearing dampers [N s/m].
    planet_bearing_stiffnesses : tuple of float
        Each planet's own bearing stiffness [N/m] (an asymmetric carrier); empty: every
        planet has ``bearing_stiffness[3]``.
    planet_bearing_dampings : tuple of float
        Each planet's own bearing damper [N s/m]; empty: every planet has
        ``bearing_damping[3]``.
    speed_ratio : float
        Sun speed over carrier speed, ``1 + Z_r/Z_s`` [-] (for the sun's load T/n).
    """

    planet_angles: tuple[float, ...]
    masses: tuple[float, float, float, float]
    inertias: tuple[float, float, float, float]
    base_radii: tuple[float, float, float]
    carrier_radius: float
    pressure_angles: tuple[float, float]
    torsional_stiffness: tuple[float, float, float]
    bearing_stiffness: tuple[float, float, float, float]
    torsional_damping: tuple[float, float, float] = (0.0, 0.0, 0.0)
    bearing_damping: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    speed_ratio: float = 5.0
    planet_bearing_stiffnesses: tuple[float, ...] = ()
    planet_bearing_dampings: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if len(self.planet_angles) < 1:
            raise ValueError(f"planet_angles={self.planet_angles!r} must hold a planet")
        if not all(m > 0 for m in (*self.masses, *self.inertias)):
            raise ValueError(f"masses={self.masses!r}, inertias={self.inertias!r} must be > 0")
        for name in ("planet_bearing_stiffnesses", "planet_bearing_dampings"):
            values = getattr(self, name)
            if values and len(values) != self.planets:
                raise ValueError(
                    f"{name}={list(values)!r} must have one entry per planet ({self.planets})"
                )
        for k_planet in (self.bearing_stiffness[3], *self.planet_bearing_stiffnesses):
            if not (0.0 < k_planet < math.inf):
                raise ValueError(
                    f"planet bearing stiffness {k_planet!r} N/m must be finite and > 0"
                )
        for c_planet in self.planet_bearing_dampings:
            if not c_planet >= 0.0:
                raise ValueError(f"planet bearing damper {c_planet!r} N s/m must be >= 0")
        for value in (*self.torsional_stiffness, *self.bearing_stiffness):
            if not value >= 0.0:
                raise ValueError(f"support stiffness {value!r} must be >= 0 or inf")

    @property
    def planets(self) -> int:
        """Number of planets N."""
        return len(self.planet_angles)

    def planet_bearing(self, planet: int) -> tuple[float, float]:
        """Stiffness [N/m] and damper [N s/m] of planet ``planet``'s (0-based) bearing."""
        k = self.planet_bearing_stiffnesses or (self.bearing_stiffness[3],) * self.planets
        c = self.planet_bearing_dampings or (self.bearing_damping[3],) * self.planets
        return k[planet], c[planet]


def lumped_set(params: PlanetaryModelParameters) -> LumpedPlanetarySet:
    """Lumped parameters of a scenario's gear set, shafts, bearings and damping ratios.

    Damping: shafts by Eq. 6 against the member's inertia (the carrier's with its planets,
    as in ``classical``), bearings ``2 xi sqrt(k m)`` against the member's mass, the planet
    bearings with ``damping.planet_pin`` against the planet's mass (as ``pin_compliant``),
    each planet's with its own stiffness when ``shafts.planet_pin_stiffnesses`` gives them.
    """
    g = params.gearset
    sh = params.shafts
    bearings = params.options.bearings
    xi = params.damping
    js, jp, jr, jc = g.inertias
    ms, mp, mr, mc = g.masses
    jc_total = jc + g.planets * mp * g.center_distance**2
    torsional = (sh.sun.stiffness, sh.ring.stiffness, sh.carrier.stiffness)
    bearing = (bearings.sun, bearings.ring, bearings.carrier, sh.planet_pin_stiffness)

    def bearing_damper(ratio: float, k: float, m: float) -> float:
        return 0.0 if not math.isfinite(k) else 2.0 * ratio * math.sqrt(k * m)

    pins = sh.planet_pin_stiffnesses

    return LumpedPlanetarySet(
        planet_angles=tuple(float(a) for a in g.planet_angles),
        masses=(ms, mp, mr, mc),
        inertias=(js, jp, jr, jc),
        base_radii=(g.sun.base_radius, g.planet.base_radius, g.ring.base_radius),
        carrier_radius=g.center_distance,
        pressure_angles=(
            g.sun_planet_operating_pressure_angle,
            g.ring_planet_operating_pressure_angle,
        ),
        torsional_stiffness=torsional,
        bearing_stiffness=bearing,
        torsional_damping=(
            _shaft_damping(xi.torsional, torsional[0], js),
            _shaft_damping(xi.torsional, torsional[1], jr),
            _shaft_damping(xi.torsional, torsional[2], jc_total),
        ),
        bearing_damping=(
            bearing_damper(bearings.sun_damping, bearing[0], ms),
            bearing_damper(bearings.ring_damping, bearing[1], mr),
            bearing_damper(bearings.carrier_damping, bearing[2], mc),
            bearing_damper(xi.planet_pin, bearing[3], mp),
        ),
        speed_ratio=1.0 + g.ring_teeth / g.sun_teeth,
        planet_bearing_stiffnesses=pins,
        planet_bearing_dampings=tuple(bearing_damper(xi.planet_pin, k, mp) for k in pins),
    )


def translational_dofs(planets: int) -> tuple[str, ...]:
    """Names of all 3 (N + 3) coordinates, before rigid supports remove any."""
    names = []
    for member in _MEMBERS:
        names += [f"{member}_x", f"{member}_y", member]
    for i in range(planets):
        names += [f"planet{i + 1}_radial", f"planet{i + 1}_tangential", f"planet{i + 1}"]
    return tuple(names)


def _planet_bearing_vectors(n: int, index: dict, psi: float, i: int, r_c: float):
    """Radial and tangential deflection vectors of planet i's bearing (see module doc)."""
    radial, tangential = np.zeros(n), np.zeros(n)
    radial[index[f"planet{i + 1}_radial"]] = 1.0
    radial[index["carrier_x"]] = -math.cos(psi)
    radial[index["carrier_y"]] = -math.sin(psi)
    tangential[index[f"planet{i + 1}_tangential"]] = 1.0
    tangential[index["carrier_x"]] = math.sin(psi)
    tangential[index["carrier_y"]] = -math.cos(psi)
    tangential[index["carrier"]] = -r_c
    return radial, tangential


def assemble_lumped(
    lumped: LumpedPlanetarySet,
    mean_sun_k: float,
    mean_ring_k: float,
    gyroscopic: bool = False,
) -> TorqueBalance:
    """The translational-torsional :class:`TorqueBalance` of a lumped set.

    Parameters
    ----------
    lumped : LumpedPlanetarySet
        Masses, radii, angles, supports.
    mean_sun_k, mean_ring_k : float
        Mean mesh stiffnesses [N/m], for the mesh damping of Eq. 7.
    gyroscopic : bool
        Fill in the rotating frame's Coriolis, centripetal and centrifugal terms.
    """
    n_p = lumped.planets
    names = translational_dofs(n_p)
    n = len(names)
    index = {name: k for k, name in enumerate(names)}
    ms, mp, mr, mc = lumped.masses
    js, jp, jr, jc = lumped.inertias
    rs, rp, rr = lumped.base_radii
    rc = lumped.carrier_radius
    a_s, a_r = lumped.pressure_angles
    member_mass = {"sun": ms, "ring": mr, "carrier": mc}
    member_inertia = {"sun": js, "ring": jr, "carrier": jc}

    mass = np.zeros((n, n))
    stiff = np.zeros((n, n))
    damp = np.zeros((n, n))
    shafts = np.zeros((n, n))
    gyro = np.zeros((n, n))
    centripetal = np.zeros((n, n))
    centrifugal = np.zeros(n)
    load = np.zeros(n)
    for k, member in enumerate(_MEMBERS):
        x, y, th = index[f"{member}_x"], index[f"{member}_y"], index[member]
        mass[x, x] = mass[y, y] = member_mass[member]
        mass[th, th] = member_inertia[member]
        k_b, c_b = lumped.bearing_stiffness[k], lumped.bearing_damping[k]
        if math.isfinite(k_b):
            stiff[x, x] = stiff[y, y] = k_b
            damp[x, x] = damp[y, y] = c_b
        k_t, c_t = lumped.torsional_stiffness[k], lumped.torsional_damping[k]
        if math.isfinite(k_t):
            stiff[th, th] += k_t
            damp[th, th] += c_t
            if member != "ring":  # the ring's support goes to the housing, not a shaft end
                shafts[th, th] = k_t
        gyro[x, y], gyro[y, x] = -2.0 * member_mass[member], 2.0 * member_mass[member]
        centripetal[x, x] = centripetal[y, y] = -member_mass[member]

    gs, gr = np.zeros((n_p, n)), np.zeros((n_p, n))
    for i, psi in enumerate(lumped.planet_angles):
        z, e, th = (index[f"planet{i + 1}{s}"] for s in ("_radial", "_tangential", ""))
        mass[z, z] = mass[e, e] = mp
        mass[th, th] = jp
        k_p, c_p = lumped.planet_bearing(i)
        for vector in _planet_bearing_vectors(n, index, psi, i, rc):
            stiff += k_p * np.outer(vector, vector)
            damp += c_p * np.outer(vector, vector)
        gyro[z, e], gyro[e, z] = -2.0 * mp, 2.0 * mp
        centripetal[z, z] = centripetal[e, e] = -mp
        centrifugal[z] = mp * rc
        line_s, line_r = psi - a_s, psi + a_r
        gs[i, index["sun_x"]], gs[i, index["sun_y"]] = -math.sin(line_s), math.cos(line_s)
        gs[i, index["sun"]] = rs
        gs[i, z], gs[i, e], gs[i, th] = -math.sin(a_s), -math.cos(a_s), rp
        gr[i, index["ring_x"]], gr[i, index["ring_y"]] = -math.sin(line_r), math.cos(line_r)
        gr[i, index["ring"]] = rr
        gr[i, z], gr[i, e], gr[i, th] = math.sin(a_r), -math.cos(a_r), -rp
    load[index["sun"]] = 1.0 / lumped.speed_ratio
    load[index["carrier"]] = -1.0

    removed = []
    for k, member in enumerate(_MEMBERS):
        if math.isinf(lumped.bearing_stiffness[k]):
            removed += [index[f"{member}_x"], index[f"{member}_y"]]
        if math.isinf(lumped.torsional_stiffness[k]):
            removed.append(index[member])
    keep = np.array([k for k in range(n) if k not in removed])

    def square(a: np.ndarray) -> np.ndarray:
        return a[np.ix_(keep, keep)]

    ring_clamped = math.isinf(lumped.torsional_stiffness[1])
    c_sun = _mesh_damping_per_ratio(mean_sun_k, jp, rp, js, rs)
    c_ring = _mesh_damping_per_ratio(mean_ring_k, jp, rp, math.inf if ring_clamped else jr, rr)
    dofs = tuple(names[k] for k in keep)
    return TorqueBalance(
        name="translational_torsional",
        dofs=dofs,
        dof_units=tuple("rad" if d in _MEMBERS or d.isalnum() else "m" for d in dofs),
        mass=square(mass),
        sun_deflection=gs[:, keep],
        ring_deflection=gr[:, keep],
        sun_force=gs[:, keep].copy(),
        ring_force=gr[:, keep].copy(),
        stiffness=square(stiff),
        damping=square(damp),
        load_per_torque=load[keep],
        sun_planet_damping=c_sun,
        ring_planet_damping=c_ring,
        symmetric=True,
        shaft_stiffness=square(shafts),
        gyroscopic=square(gyro) if gyroscopic else None,
        centripetal_stiffness=square(centripetal) if gyroscopic else None,
        centrifugal_load=centrifugal[keep] if gyroscopic else None,
        sun_line_angles=np.array(lumped.planet_angles) - a_s,
    )


def assemble_translational(
    params: PlanetaryModelParameters, mean_sun_k: float, mean_ring_k: float
) -> TorqueBalance:
    """The translational-torsional structure of a scenario (``model.dofs``)."""
    return assemble_lumped(
        lumped_set(params), mean_sun_k, mean_ring_k, gyroscopic=params.options.gyroscopic
    )
