"""2K-H planetary gear-set geometry.

All quantities are SI (metres, radians, kilograms). Units are converted once, at the
scenario boundary (:mod:`planetias.scenarios`).

The profile-shift convention and the spur gear itself: :mod:`planetias.model.spur_gear`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .spur_gear import (
    GearGeometryError,
    Material,
    SpurGear,
    inverse_involute,
    involute,
)

__all__ = [
    "GearGeometryError",
    "Material",
    "PlanetaryGearSet",
    "SpurGear",
    "inverse_involute",
    "involute",
]


def _external_operating_pressure_angle(gear1: SpurGear, gear2: SpurGear, center: float) -> float:
    cos_w = (gear1.base_radius + gear2.base_radius) / center
    if not 0 < cos_w < 1:
        raise GearGeometryError(
            f"centre distance {center * 1e3:.4f} mm cannot mesh teeth {gear1.teeth}/{gear2.teeth} "
            f"(base radii sum {(gear1.base_radius + gear2.base_radius) * 1e3:.4f} mm)"
        )
    return math.acos(cos_w)


def _internal_operating_pressure_angle(planet: SpurGear, ring: SpurGear, center: float) -> float:
    cos_w = (ring.base_radius - planet.base_radius) / center
    if not 0 < cos_w < 1:
        raise GearGeometryError(
            f"centre distance {center * 1e3:.4f} mm cannot mesh planet {planet.teeth} teeth "
            f"inside ring {ring.teeth} teeth"
        )
    return math.acos(cos_w)


@dataclass(frozen=True)
class PlanetaryGearSet:
    """A 2K-H planetary gear set with a fixed ring, sun input and carrier output.

    Parameters
    ----------
    planets : int
        Number of equally spaced planets N [-].
    sun_teeth, planet_teeth, ring_teeth : int
        Tooth counts Z_s, Z_p, Z_r [-] (the paper's N_s, N_p, N_r, Eqs. 15-17).
    module : float
        Module m [m].
    pressure_angle : float
        Standard pressure angle alpha [rad].
    face_width : float
        Face width L [m], the same on every gear.
    masses : tuple of float
        Masses of (sun, planet, ring, carrier) [kg] (Table 1).
    center_distance : float or None
        Carrier radius r_c, the operating centre distance of both pairs [m]. ``None`` takes the
        standard sun-planet distance ``m (Z_s + Z_p)/2``.
    sun_profile_shift, planet_profile_shift : float
        Profile-shift coefficients [-]. The sun's is derived from the centre distance when
        ``None``.
    ring_profile_shift : float or None
        The ring's [-]; ``None`` derives it from the centre distance, which reconciles a
        ring-planet pair that is not standard (Table 1: 84 teeth where 21 + 2*31 = 83).
    ring_tip : {"standard", "shifted"}
        ``"standard"`` keeps the ring's tip circle at ``r_r - m`` whatever its shift (a ring
        blank bored to the standard diameter); ``"shifted"`` moves it with the shift.
    material : Material
        Gear material.
    planet_clearance : float
        Least gap between neighbouring planets' tip circles [m].
    planet_position_errors : tuple of float
        Angular position error of each planet on the carrier [rad], one per planet (empty:
        equally spaced). They move the planets' angles ``psi_i``, hence their meshes'
        phases and the lines of action; they break the in-phase cancellation of
        sun-fixed excitations in the carrier torque.
    mesh_phase_errors : tuple of float
        Extra phase of each planet's sun-planet mesh [mesh cycles], one per planet (empty:
        none): a planet's tooth indexing between its two meshes, or its assembly, a
        fraction of a tooth off.
    given_inertias : tuple of (float or None)
        Polar moments of inertia of (sun, one planet, ring, carrier) [kg m^2] as given; an
        entry ``None`` takes the disc estimate of :attr:`disc_inertias`. Every model uses
        :attr:`inertias`, which combines the two: a real hub, ring or carrier is not a
        disc of its base circle.
    """

    planets: int
    sun_teeth: int
    planet_teeth: int
    ring_teeth: int
    module: float
    pressure_angle: float
    face_width: float
    masses: tuple[float, float, float, float]
    center_distance: float | None = None
    sun_profile_shift: float | None = 0.0
    planet_profile_shift: float = 0.0
    ring_profile_shift: float | None = None
    ring_tip: str = "standard"
    material: Material = field(default_factory=Material)
    planet_clearance: float = 1e-3
    planet_position_errors: tuple[float, ...] = ()
    mesh_phase_errors: tuple[float, ...] = ()
    given_inertias: tuple[float | None, ...] = (None, None, None, None)

    def __post_init__(self) -> None:
        for name in ("planets", "sun_teeth", "planet_teeth", "ring_teeth"):
            value = getattr(self, name)
            if isinstance(value, bool) or not float(value).is_integer() or value <= 0:
                raise GearGeometryError(f"{name}={value!r} must be a positive integer")
            object.__setattr__(self, name, int(value))
        if self.planets < 1:
            raise GearGeometryError(f"planets={self.planets!r} must be >= 1")
        if self.ring_teeth <= self.planet_teeth + self.sun_teeth:
            raise GearGeometryError(
                f"ring_teeth={self.ring_teeth} must exceed sun_teeth + planet_teeth = "
                f"{self.sun_teeth + self.planet_teeth} for the planets to fit between sun and ring"
            )
        if (self.sun_teeth + self.ring_teeth) % self.planets != 0:
            raise GearGeometryError(
                f"(sun_teeth + ring_teeth)/planets = ({self.sun_teeth} + {self.ring_teeth})/"
                f"{self.planets} = {(self.sun_teeth + self.ring_teeth) / self.planets:.4g} is not "
                "an integer, so the planets cannot be equally spaced"
            )
        for name in ("planet_position_errors", "mesh_phase_errors"):
            values = tuple(float(v) for v in getattr(self, name))
            if values and len(values) != self.planets:
                raise GearGeometryError(
                    f"{name}={list(values)!r} must have one entry per planet ({self.planets})"
                )
            if not all(math.isfinite(v) and abs(v) < 0.5 for v in values):
                raise GearGeometryError(f"{name}={list(values)!r} must be finite and below 0.5")
            object.__setattr__(self, name, values)
        if len(self.masses) != 4 or not all(m > 0 for m in self.masses):
            raise GearGeometryError(f"masses={self.masses!r} kg must be four positive values")
        self._check_given_inertias()
        if self.ring_tip not in {"standard", "shifted"}:
            raise GearGeometryError(f"ring_tip={self.ring_tip!r} is not 'standard' or 'shifted'")
        standard = self.module * (self.sun_teeth + self.planet_teeth) / 2.0
        center = standard if self.center_distance is None else float(self.center_distance)
        if not 0.5 * standard < center < 1.5 * standard:
            raise GearGeometryError(
                f"center_distance={center * 1e3:.4f} mm is far from the standard sun-planet "
                f"distance {standard * 1e3:.4f} mm"
            )
        object.__setattr__(self, "center_distance", center)
        if self.sun_profile_shift is None:
            object.__setattr__(self, "sun_profile_shift", self._derived_sun_shift())
        if self.ring_profile_shift is None:
            object.__setattr__(self, "ring_profile_shift", self._derived_ring_shift())
        self._check_shifts_reconcile()
        self._check_planets_clear()
        _ = (self.sun, self.planet, self.ring)  # validates each gear
        for name, eps in (
            ("sun-planet", self.sun_planet_contact_ratio),
            ("ring-planet", self.ring_planet_contact_ratio),
        ):
            if eps < 1.0:
                raise GearGeometryError(
                    f"{name} contact ratio {eps:.3f} is below 1: the mesh loses contact"
                )

    def _check_given_inertias(self) -> None:
        given = tuple(self.given_inertias)
        ok = len(given) == 4 and all(
            j is None
            or (
                isinstance(j, (int, float))
                and not isinstance(j, bool)
                and math.isfinite(j)
                and j > 0
            )
            for j in given
        )
        if not ok:
            raise GearGeometryError(
                f"given_inertias={list(given)!r} kg m^2 must be four values (sun, planet, ring, "
                "carrier), each finite and > 0 or None (the disc estimate)"
            )
        object.__setattr__(
            self, "given_inertias", tuple(None if j is None else float(j) for j in given)
        )

    # -- gears -----------------------------------------------------------------------------
    def _gear(self, teeth: int, shift: float, internal: bool = False) -> SpurGear:
        tip = None
        if internal and self.ring_tip == "shifted":
            tip = self.module * (teeth / 2.0 - 1.0 + shift)
        return SpurGear(
            teeth=teeth,
            module=self.module,
            pressure_angle=self.pressure_angle,
            face_width=self.face_width,
            profile_shift=shift,
            internal=internal,
            tip_radius=tip,
        )

    @property
    def sun(self) -> SpurGear:
        """The sun gear."""
        return self._gear(self.sun_teeth, self.sun_profile_shift)

    @property
    def planet(self) -> SpurGear:
        """One planet gear (all are identical)."""
        return self._gear(self.planet_teeth, self.planet_profile_shift)

    @property
    def ring(self) -> SpurGear:
        """The internal ring gear."""
        return self._gear(self.ring_teeth, self.ring_profile_shift, internal=True)

    # -- centre distance and operating pressure angles ---------------------------------------
    def _derived_sun_shift(self) -> float:
        alpha = self.pressure_angle
        sun = SpurGear(self.sun_teeth, self.module, alpha, self.face_width, 0.0)
        planet = SpurGear(self.planet_teeth, self.module, alpha, self.face_width, 0.0)
        alpha_w = _external_operating_pressure_angle(sun, planet, self.center_distance)
        total = (
            (involute(alpha_w) - involute(alpha))
            * (self.sun_teeth + self.planet_teeth)
            / (2.0 * math.tan(alpha))
        )
        return total - self.planet_profile_shift

    def _derived_ring_shift(self) -> float:
        alpha = self.pressure_angle
        planet = SpurGear(self.planet_teeth, self.module, alpha, self.face_width, 0.0)
        ring = SpurGear(self.ring_teeth, self.module, alpha, self.face_width, 0.0, internal=True)
        alpha_w = _internal_operating_pressure_angle(planet, ring, self.center_distance)
        diff = (
            (involute(alpha_w) - involute(alpha))
            * (self.ring_teeth - self.planet_teeth)
            / (2.0 * math.tan(alpha))
        )
        return diff + self.planet_profile_shift

    def _check_shifts_reconcile(self) -> None:
        alpha = self.pressure_angle
        tan = math.tan(alpha)
        inv_sp = involute(alpha) + 2 * tan * (
            self.sun_profile_shift + self.planet_profile_shift
        ) / (self.sun_teeth + self.planet_teeth)
        inv_rp = involute(alpha) + 2 * tan * (
            self.ring_profile_shift - self.planet_profile_shift
        ) / (self.ring_teeth - self.planet_teeth)
        for name, inv_w, radius_term in (
            ("sun-planet", inv_sp, self.module * (self.sun_teeth + self.planet_teeth) / 2),
            ("ring-planet", inv_rp, self.module * (self.ring_teeth - self.planet_teeth) / 2),
        ):
            if inv_w <= 0:
                raise GearGeometryError(
                    f"{name} profile shifts give a non-positive involute of the operating "
                    f"pressure angle ({inv_w:.3g})"
                )
            a_w = radius_term * math.cos(alpha) / math.cos(inverse_involute(inv_w))
            if abs(a_w - self.center_distance) > 1e-9:
                raise GearGeometryError(
                    f"{name} centre distance from its profile shifts is {a_w * 1e3:.4f} mm but "
                    f"the carrier radius is {self.center_distance * 1e3:.4f} mm; give consistent "
                    "shifts or leave the sun/ring shift out to derive it"
                )

    def _check_planets_clear(self) -> None:
        if self.planets < 2:
            return
        spacing = 2.0 * self.center_distance * math.sin(math.pi / self.planets)
        tip_diameter = 2.0 * self.planet.tip_radius_actual
        if spacing <= tip_diameter + self.planet_clearance:
            raise GearGeometryError(
                f"{self.planets} planets collide: centre spacing {spacing * 1e3:.3f} mm is not "
                f"more than the tip diameter {tip_diameter * 1e3:.3f} mm plus clearance "
                f"{self.planet_clearance * 1e3:.3f} mm"
            )

    @property
    def sun_planet_operating_pressure_angle(self) -> float:
        """Operating pressure angle of the sun-planet pair alpha_w,sp [rad]."""
        return _external_operating_pressure_angle(self.sun, self.planet, self.center_distance)

    @property
    def ring_planet_operating_pressure_angle(self) -> float:
        """Operating pressure angle of the ring-planet pair alpha_w,rp [rad]."""
        return _internal_operating_pressure_angle(self.planet, self.ring, self.center_distance)

    # -- contact ratios --------------------------------------------------------------------
    @property
    def sun_planet_contact_ratio(self) -> float:
        """Transverse contact ratio of the external sun-planet pair [-].

        ``(sqrt(ra_s^2 - rb_s^2) + sqrt(ra_p^2 - rb_p^2) - a_w sin(alpha_w)) / p_b``.
        """
        s, p = self.sun, self.planet
        path = (
            math.sqrt(s.tip_radius_actual**2 - s.base_radius**2)
            + math.sqrt(p.tip_radius_actual**2 - p.base_radius**2)
            - self.center_distance * math.sin(self.sun_planet_operating_pressure_angle)
        )
        return path / s.base_pitch

    @property
    def ring_planet_contact_ratio(self) -> float:
        """Transverse contact ratio of the internal ring-planet pair [-].

        ``(sqrt(ra_p^2 - rb_p^2) - sqrt(ra_r^2 - rb_r^2) + a_w sin(alpha_w)) / p_b``, with the
        ring's tip radius its innermost.
        """
        p, r = self.planet, self.ring
        path = (
            math.sqrt(p.tip_radius_actual**2 - p.base_radius**2)
            - math.sqrt(r.tip_radius_actual**2 - r.base_radius**2)
            + self.center_distance * math.sin(self.ring_planet_operating_pressure_angle)
        )
        return path / p.base_pitch

    # -- kinematics of the assembly --------------------------------------------------------
    @property
    def position_errors(self) -> tuple[float, ...]:
        """Each planet's position error [rad], zeros where none is given (N entries)."""
        return self.planet_position_errors or (0.0,) * self.planets

    @property
    def planet_angles(self) -> np.ndarray:
        """Angular positions psi_i of the planets in the carrier frame [rad], i = 0..N-1.

        Equally spaced, ``2 pi i / N``, plus :attr:`planet_position_errors`.
        """
        nominal = 2.0 * np.pi * np.arange(self.planets) / self.planets
        if self.planet_position_errors:
            return nominal + np.asarray(self.planet_position_errors)
        return nominal

    @property
    def excitation_period(self) -> float:
        """Carrier angle over which the sun-fixed excitations repeat [rad].

        The sun turns relative to the carrier by (Z_r/Z_s) per carrier radian (Eq. 17), so a
        sun-fixed fault or eccentricity repeats every ``2 pi Z_s / Z_r`` of carrier angle; the
        mesh period ``2 pi / Z_r`` divides it Z_s times. (A quarter carrier revolution for
        Table 1.) A faulty planet or ring tooth does not repeat over it (``2 pi Z_p / Z_r``
        and ``2 pi``): the period of a model's actual excitation is
        :meth:`~planetias.model.dynamics.PlanetaryModel.excitation_period_of`
        (:func:`~planetias.model.fault_timing.excitation_period`).
        """
        return 2.0 * np.pi * self.sun_teeth / self.ring_teeth

    @property
    def sun_planet_phases(self) -> np.ndarray:
        """Mesh phase of each sun-planet mesh, in mesh cycles in [0, 1) [-].

        Sun-planet mesh i at carrier angle phi is at mesh position
        ``u = Z_r phi/(2 pi) + gamma_s,i`` with ``gamma_s,i = -Z_s psi_i/(2 pi) mod 1``: the
        number of sun teeth that have passed planet i's pitch point, with sun tooth 0 at
        planet 0's pitch point at phi = 0 (Parker and Lin 2004, J. Mech. Des. 126:365). The
        reference pair is at the pitch point where ``u`` is an integer.
        """
        phases = -self.sun_teeth * self.planet_angles / (2 * np.pi)
        if self.mesh_phase_errors:
            phases = phases + np.asarray(self.mesh_phase_errors)
        return np.mod(phases, 1.0)

    @property
    def ring_planet_phases(self) -> np.ndarray:
        """Mesh phase of each ring-planet mesh, in mesh cycles in [0, 1) [-].

        Ring-planet mesh i at carrier angle phi is at ``u = Z_r phi/(2 pi) + gamma_r,i``.
        The ring turns at -1 relative to the carrier, so ring teeth pass planet i at the same
        rate Z_r/(2 pi) as the sun's; ``gamma_r,i = Z_r psi_i/(2 pi) + gamma_rs``, which
        equals ``gamma_s,i + gamma_rs (mod 1)`` because (Z_s + Z_r)/N is an integer.
        """
        return np.mod(self.ring_teeth * self.planet_angles / (2 * np.pi) + self.ring_sun_phase, 1.0)

    @property
    def ring_sun_phase(self) -> float:
        """Phase of each planet's ring mesh behind its sun mesh, gamma_rs, in mesh cycles [-].

        The sun and the ring load opposite flanks of a planet's teeth, on opposite sides of
        the planet. Following the flanks from one pitch point to the other through half a
        planet turn gives, for pitch-point passages,
        ``gamma_rs = frac(Z_p/2 - s_p/p - Z_p (2 inv(a) - inv(a_w,sp) - inv(a_w,rp))/(2 pi))``
        with ``s_p`` the planet's reference tooth thickness and ``p = pi m`` (Parker and Lin
        2004 for standard gears; the involute terms carry the operating pressure angles of a
        shifted set).
        """
        p = self.planet
        inv_terms = (
            2.0 * involute(self.pressure_angle)
            - involute(self.sun_planet_operating_pressure_angle)
            - involute(self.ring_planet_operating_pressure_angle)
        )
        value = (
            self.planet_teeth / 2.0
            - p.pitch_tooth_thickness / (math.pi * p.module)
            - self.planet_teeth * inv_terms / (2.0 * math.pi)
        )
        return float(np.mod(value, 1.0))

    def faulty_tooth_pitch_position(self, tooth: int, planet: int) -> float:
        """Sun-planet mesh position u (mod Z_s) at which sun ``tooth`` meets ``planet`` [-].

        Sun tooth j sits at angle ``2 pi j / Z_s`` on the sun; it reaches planet i's pitch
        point when ``u_i = -j (mod Z_s)`` with ``u_i`` as in :attr:`sun_planet_phases`,
        shifted to the integer grid of that mesh.
        """
        if not 0 <= tooth < self.sun_teeth:
            raise GearGeometryError(f"{tooth=} must be in [0, {self.sun_teeth})")
        if not 0 <= planet < self.planets:
            raise GearGeometryError(f"{planet=} must be in [0, {self.planets})")
        shift = self.sun_teeth * self.planet_angles[planet] / (2 * np.pi)
        return float(np.mod(-tooth + shift + self.sun_planet_phases[planet], self.sun_teeth))

    # -- inertias and radii for the lumped-parameter model ----------------------------------
    @property
    def sun_mass(self) -> float:
        """Sun mass [kg]."""
        return self.masses[0]

    @property
    def planet_mass(self) -> float:
        """Mass of one planet [kg]."""
        return self.masses[1]

    @property
    def ring_mass(self) -> float:
        """Ring mass [kg]."""
        return self.masses[2]

    @property
    def carrier_mass(self) -> float:
        """Carrier mass [kg]."""
        return self.masses[3]

    @property
    def disc_inertias(self) -> tuple[float, float, float, float]:
        """Disc estimates of the polar moments (J_s, J_p, J_r, J_c) [kg m^2].

        Assumption (2) of Section 2.1: each part is a disc of diameter equal to its base
        circle, ``J = m r_b^2 / 2`` (the ring too, as the paper states, although an annulus
        would be more realistic; the ring is held by its torsional support in any case); the
        carrier a disc of radius r_c, ``m r_c^2 / 2``.
        """
        js = 0.5 * self.sun_mass * self.sun.base_radius**2
        jp = 0.5 * self.planet_mass * self.planet.base_radius**2
        jr = 0.5 * self.ring_mass * self.ring.base_radius**2
        jc = 0.5 * self.carrier_mass * self.center_distance**2
        return js, jp, jr, jc

    @property
    def inertias(self) -> tuple[float, float, float, float]:
        """Polar moments of inertia (J_s, J_p, J_r, J_c) the models use [kg m^2].

        Each is the given one (:attr:`given_inertias`) where there is one, else the disc
        estimate (:attr:`disc_inertias`). The carrier's is the carrier's own, without the
        planets it carries.
        """
        pairs = zip(self.given_inertias, self.disc_inertias, strict=True)
        js, jp, jr, jc = (d if j is None else j for j, d in pairs)
        return js, jp, jr, jc

    @property
    def inertias_given(self) -> tuple[bool, ...]:
        """For (sun, planet, ring, carrier): True where the inertia was given, not estimated."""
        return tuple(j is not None for j in self.given_inertias)
