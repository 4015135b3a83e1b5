"""A spur gear's geometry, its material, and the involute function.

All quantities are SI (metres, radians, kilograms).

Profile-shift convention
------------------------
For the external sun and planet, a positive profile-shift coefficient ``x`` moves the
generating rack away from the gear centre (thicker tooth at the pitch circle, larger tip
circle). For the internal ring, a positive ``x`` moves the generating shaper *away from the
ring centre* (into the rim): the ring's tooth space at the pitch circle widens and its tooth
thins, so ``s_ring = m*(pi/2 - 2*x*tan(alpha))``. With these conventions the operating
pressure angle of a pair follows from the involute function

* external pair:  ``inv(alpha_w) = inv(alpha) + 2*tan(alpha)*(x1 + x2)/(z1 + z2)``
* internal pair:  ``inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x_r - x_p)/(z_r - z_p)``

and the operating centre distance is ``a_w = a_0*cos(alpha)/cos(alpha_w)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

__all__ = [
    "STEEL_POISSON_RATIO",
    "STEEL_YOUNGS_MODULUS_PA",
    "GearGeometryError",
    "Material",
    "SpurGear",
    "inverse_involute",
    "involute",
]

STEEL_YOUNGS_MODULUS_PA = 2.1e11
STEEL_POISSON_RATIO = 0.28


class GearGeometryError(ValueError):
    """A gear or gear set that cannot exist or cannot be assembled as described."""


def involute(angle_rad: float) -> float:
    """Involute function ``inv(a) = tan(a) - a`` [rad]."""
    return math.tan(angle_rad) - angle_rad


def inverse_involute(value: float) -> float:
    """Angle ``a`` in (0, pi/2) with ``tan(a) - a == value`` [rad]."""
    if not value >= 0.0:
        raise GearGeometryError(f"involute {value=} must be non-negative")
    if value == 0.0:
        return 0.0
    return brentq(lambda a: involute(a) - value, 1e-9, math.pi / 2 - 1e-9, xtol=1e-15, rtol=1e-15)


@dataclass(frozen=True)
class Material:
    """Linear-elastic gear material.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E [Pa] (Table 1: 2.1e5 MPa).
    poisson_ratio : float
        Poisson's ratio nu [-] (Table 1: 0.28).
    """

    youngs_modulus: float = STEEL_YOUNGS_MODULUS_PA
    poisson_ratio: float = STEEL_POISSON_RATIO

    def __post_init__(self) -> None:
        if not self.youngs_modulus > 0:
            raise GearGeometryError(f"youngs_modulus={self.youngs_modulus!r} Pa must be > 0")
        if not -1.0 < self.poisson_ratio < 0.5:
            raise GearGeometryError(f"poisson_ratio={self.poisson_ratio!r} must be in (-1, 0.5)")

    @property
    def shear_modulus(self) -> float:
        """Shear modulus G = E / (2 (1 + nu)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


@dataclass(frozen=True)
class SpurGear:
    """One involute spur gear, external or internal.

    Parameters
    ----------
    teeth : int
        Number of teeth z [-].
    module : float
        Module m [m].
    pressure_angle : float
        Standard (generating) pressure angle alpha [rad].
    face_width : float
        Face width L [m].
    profile_shift : float
        Profile-shift coefficient x [-] (sign convention in the module docstring).
    internal : bool
        True for an internal (ring) gear.
    addendum_coefficient : float
        h_a* [-]; the tip radius is ``r + m*(h_a* + x)`` external, ``r - m*h_a*`` internal
        unless ``tip_radius`` is given.
    dedendum_coefficient : float
        h_f* [-]; the root radius is ``r - m*(h_f* - x)`` external, ``r + m*(h_f* + x)``
        internal.
    tip_radius : float or None
        Explicit tip radius [m], overriding the addendum rule (topping of a ring blank).
    """

    teeth: int
    module: float
    pressure_angle: float
    face_width: float
    profile_shift: float = 0.0
    internal: bool = False
    addendum_coefficient: float = 1.0
    dedendum_coefficient: float = 1.25
    tip_radius: float | None = None

    def __post_init__(self) -> None:
        if isinstance(self.teeth, bool) or not float(self.teeth).is_integer() or self.teeth <= 0:
            raise GearGeometryError(f"teeth={self.teeth!r} must be a positive integer")
        object.__setattr__(self, "teeth", int(self.teeth))
        if not self.module > 0:
            raise GearGeometryError(f"module={self.module!r} m must be > 0")
        if not 0 < self.pressure_angle < math.radians(45):
            raise GearGeometryError(
                f"pressure_angle={math.degrees(self.pressure_angle)!r} deg must be in (0, 45)"
            )
        if not self.face_width > 0:
            raise GearGeometryError(f"face_width={self.face_width!r} m must be > 0")
        if not -1.5 < self.profile_shift < 1.5:
            raise GearGeometryError(f"profile_shift={self.profile_shift!r} must be in (-1.5, 1.5)")
        if self.internal:
            if self.tip_radius_actual <= self.base_radius:
                raise GearGeometryError(
                    f"internal gear with {self.teeth} teeth: tip radius "
                    f"{self.tip_radius_actual * 1e3:.3f} mm is not above the base radius "
                    f"{self.base_radius * 1e3:.3f} mm, so its tips would not be involute"
                )
        elif self.undercut:
            raise GearGeometryError(
                f"external gear with teeth={self.teeth} and profile_shift={self.profile_shift} "
                f"is undercut at pressure angle {math.degrees(self.pressure_angle):.1f} deg: "
                f"needs x >= {self.minimum_profile_shift:.3f}"
            )

    @property
    def pitch_radius(self) -> float:
        """Reference (pitch) radius r = m z / 2 [m]."""
        return self.module * self.teeth / 2.0

    @property
    def base_radius(self) -> float:
        """Base radius r_b = r cos(alpha) [m]."""
        return self.pitch_radius * math.cos(self.pressure_angle)

    @property
    def base_pitch(self) -> float:
        """Base pitch p_b = pi m cos(alpha) [m]."""
        return math.pi * self.module * math.cos(self.pressure_angle)

    @property
    def tip_radius_actual(self) -> float:
        """Tip (addendum) radius [m]; for the ring the innermost radius of its teeth."""
        if self.tip_radius is not None:
            return self.tip_radius
        m, r = self.module, self.pitch_radius
        if self.internal:
            return r - m * self.addendum_coefficient
        return r + m * (self.addendum_coefficient + self.profile_shift)

    @property
    def root_radius(self) -> float:
        """Root (dedendum) radius [m]; for the ring the outermost radius of its spaces."""
        m, r = self.module, self.pitch_radius
        if self.internal:
            return r + m * (self.dedendum_coefficient + self.profile_shift)
        return r - m * (self.dedendum_coefficient - self.profile_shift)

    @property
    def pitch_tooth_thickness(self) -> float:
        """Circular tooth thickness on the reference circle [m]."""
        shift = -self.profile_shift if self.internal else self.profile_shift
        return self.module * (math.pi / 2.0 + 2.0 * shift * math.tan(self.pressure_angle))

    @property
    def base_half_tooth_angle(self) -> float:
        """Half tooth angle on the base circle, alpha_2 of Eqs. 9-11 [rad].

        For an external tooth ``s/(2r) + inv(alpha)``. For an internal tooth the flanks of the
        involute curve toward each other going outward, so the half angle on the base circle
        is ``s/(2r) - inv(alpha)``.
        """
        half = self.pitch_tooth_thickness / (2.0 * self.pitch_radius)
        inv = involute(self.pressure_angle)
        return half - inv if self.internal else half + inv

    @property
    def minimum_profile_shift(self) -> float:
        """Smallest x for no undercut of an external gear by a rack, 1 - z sin^2(a)/2 [-]."""
        return self.addendum_coefficient - self.teeth * math.sin(self.pressure_angle) ** 2 / 2.0

    @property
    def undercut(self) -> bool:
        """True when the generating rack undercuts this external gear."""
        return not self.internal and self.profile_shift < self.minimum_profile_shift - 1e-12
