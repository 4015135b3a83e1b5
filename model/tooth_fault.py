"""Localized sun-tooth fault: the faulty pair's stiffness loss along its engagement (Sec. 3.2).

While the faulty sun tooth is in mesh its pair's stiffness is

    ``k_fault(u) = k_pair(u) (1 - stiffness_loss * w(u))``,

with ``w(u)`` in [0, 1], ``max w = 1`` (so ``stiffness_loss`` is the *peak* fractional loss),
``u`` the faulty pair's mesh position (0 at its pitch point) and ``w = 0`` outside its healthy
engagement ``[-eps_a, eps_r]``: the fault lowers the stiffness only while that tooth is in
mesh. Three kinds (:class:`~.parameters.SunToothFault`):

``uniform``
    ``w = 1`` over the engagement; ``stiffness_loss`` is given.
``thickness`` (the paper's model)
    The faulty tooth's loaded flank is thinned by ``thickness_reduction`` (normal to the
    flank) over its working height, from its start of active profile to the tip. Two effects:

    1. every section of the working height is thinner, ``2h -> 2h - Delta sqrt(1 + h'^2)``:
       lower bending, shear and axial stiffness (the centroid shift of the now unsymmetric
       section is neglected);
    2. the thinned flank stands ``Delta`` behind its neighbours along the line of action.
       Under a static mesh deflection ``delta < Delta`` it closes that gap only while it is the
       *only* pair in contact, so it carries load over the single-contact part of its
       engagement, ``[eps_r - 1, 1 - eps_a]``, and not in the double-contact parts: its active
       profile is shortened and its contact ratio falls from eps to ``2 - eps`` (the paper:
       "a decrease in the contact ratio when the faulted tooth engages in meshing, as well as
       a reduction in the length of the meshing line"). With ``mesh_deflection > Delta`` the
       gap is closed throughout and only effect 1 remains. The implied peak loss is then 1
       (contact lost), outside the [0, 1) range of ``SunToothFault.stiffness_loss``; use the
       returned value with the profile. Not modelled: the transmission error ``Delta``
       itself (a displacement excitation while the thinned tooth carries the load alone),
       and the ``Delta/p_b`` shift of its contact timing (1 % of a mesh cycle for 50 um).
``spall``
    A rectangular spall ``spall_depth`` deep, ``spall_width`` along the face and
    ``spall_length`` along the involute profile, centred on the operating pitch circle unless
    ``spall_center_radius`` is given (pitting starts near the pitch line). While the contact
    is on the spall the contact width is ``L - spall_width`` for the Hertzian stiffness and
    the sun tooth's sections (Chaari et al. 2008 / Ma et al. 2015 style); for contacts above
    it, the sections under the spall have a layer ``spall_depth`` missing over the spall
    width. A spall as wide as the face breaks the contact over its length.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass

import numpy as np

from .fourier import PiecewiseCurve
from .geometry import PlanetaryGearSet
from .parameters import SunToothFault
from .potential_energy import SectionDamage, single_pair_stiffness
from .tooth_profile import ToothSection, mesh_kinematics

__all__ = ["FaultProfile", "fault_loss_profile"]


@dataclass(frozen=True, eq=False)
class FaultProfile:
    """Shape ``w(u)`` of the faulty pair's stiffness loss, callable on ``u`` [mesh cycles].

    Attributes
    ----------
    kind : str
        The fault kind.
    curve : PiecewiseCurve
        ``w`` over the healthy engagement, with jumps where contact is lost or the contact
        crosses a spall edge; zero outside.
    engagement : tuple of float
        The healthy engagement ``(-eps_a, eps_r)`` [mesh cycles].
    mean_loss : float
        Mean of ``stiffness_loss * w`` over the engagement [-].
    """

    kind: str
    curve: PiecewiseCurve
    engagement: tuple[float, float]
    mean_loss: float

    def __call__(self, u) -> np.ndarray:
        """``w(u)`` [-]; zero outside the engagement."""
        return self.curve(u)

    def samples(self, n_points: int) -> tuple[np.ndarray, np.ndarray]:
        """Positions and values of ``w`` with both sides of every jump (see PiecewiseCurve)."""
        return self.curve.resample(n_points)


def _segments_curve(edges, values_of) -> PiecewiseCurve:
    xs, vs = [], []
    for a, b in itertools.pairwise(edges):
        if b - a <= 1e-12:
            continue
        x, v = values_of(a, b)
        xs.append(x)
        vs.append(v)
    return PiecewiseCurve(np.concatenate(xs), np.concatenate(vs))


def _spall_band(section, kinematics, fault, center_radius):
    rb = kinematics.driver.base_radius
    roll_c = math.sqrt(max(center_radius**2 - rb**2, 0.0))
    arc_c = roll_c**2 / (2.0 * rb)  # involute arc length from the base circle
    half = 0.5 * fault.spall_length
    rolls = [math.sqrt(2.0 * rb * max(arc_c - half, 0.0)), math.sqrt(2.0 * rb * (arc_c + half))]
    tan_w = math.tan(kinematics.operating_pressure_angle)
    u_band = [(roll - rb * tan_w) / kinematics.base_pitch for roll in rolls]
    x_band = [float(section.x_of_y(section.flank_point(math.hypot(rb, r))[1])) for r in rolls]
    return u_band, x_band


@functools.lru_cache(maxsize=64)
def _profile_cached(
    gearset, fault, n_points, fillet_foundation, root, bore_ratio, delta_a, deflection, center
):
    kin = mesh_kinematics(gearset, "sun_planet", delta_a)
    material, width = gearset.material, gearset.face_width
    start, end = -kin.approach, kin.recess
    eps = kin.contact_ratio
    options = {
        "root": root,
        "fillet_foundation": fillet_foundation,
        "bore_radius_ratio": bore_ratio,
    }

    def stiffness(u, **kw):
        return single_pair_stiffness(
            kin, u, material.youngs_modulus, material.poisson_ratio, width, **options, **kw
        )

    def grid(a, b):
        return np.linspace(a, b, max(8, math.ceil(n_points * (b - a) / eps)))

    section = ToothSection.from_gear(gearset.sun, root=root)
    if fault.kind == "uniform":
        curve = PiecewiseCurve([start, end], [1.0, 1.0])
        loss = float(fault.stiffness_loss)
    else:
        if fault.kind == "thickness":
            delta = fault.thickness_reduction
            sap_y = section.flank_point(float(kin.driver_radius(start)))[1]
            damage = SectionDamage(float(section.x_of_y(sap_y)), section.length, delta, width)
            edges = [start, end]
            gap_open = delta > 0 and deflection <= delta
            if gap_open and eps < 2.0:
                edges = sorted({start, end, max(start, end - 1.0), min(end, 1.0 + start)})

            def fraction(a, b):
                u = grid(a, b)
                if delta == 0:
                    return u, np.zeros_like(u)
                alone = end - 1.0 < 0.5 * (a + b) < 1.0 + start
                if gap_open and not alone:
                    return u, np.ones_like(u)
                return u, 1.0 - stiffness(u, driver_damage=damage) / stiffness(u)

        else:
            center = (
                center
                if center is not None
                else gearset.sun.base_radius / math.cos(kin.operating_pressure_angle)
            )
            (u_lo, u_hi), (x_lo, x_hi) = _spall_band(section, kin, fault, center)
            active = fault.spall_depth > 0 and fault.spall_width > 0 and fault.spall_length > 0
            band = SectionDamage(x_lo, x_hi, fault.spall_depth, min(fault.spall_width, width))
            edges = sorted(
                {start, end, float(np.clip(u_lo, start, end)), float(np.clip(u_hi, start, end))}
            )
            contact_width = width - fault.spall_width

            def fraction(a, b):
                u = grid(a, b)
                if not active:
                    return u, np.zeros_like(u)
                on_spall = u_lo < 0.5 * (a + b) < u_hi
                if on_spall and contact_width <= 0:
                    return u, np.ones_like(u)
                if on_spall:
                    faulty = stiffness(u, contact_width=np.full(u.shape, contact_width))
                else:
                    faulty = stiffness(u, driver_damage=band)
                return u, 1.0 - faulty / stiffness(u)

        raw = _segments_curve(edges, fraction)
        peak = float(np.max(raw.values))
        if peak > 0:
            curve = PiecewiseCurve(raw.x, np.clip(raw.values / peak, 0.0, 1.0))
        else:
            curve = PiecewiseCurve(raw.x, np.zeros_like(raw.values))
        loss = peak if fault.stiffness_loss is None else float(fault.stiffness_loss)
    mean = loss * curve.integral() / eps
    return loss, FaultProfile(fault.kind, curve, (start, end), float(mean))


def fault_loss_profile(
    gearset: PlanetaryGearSet,
    fault: SunToothFault,
    *,
    n_points: int = 201,
    fillet_foundation: bool = False,
    root: str = "root_circle",
    bore_radius_ratio: float = 0.5,
    center_distance_change: float = 0.0,
    mesh_deflection: float = 0.0,
    spall_center_radius: float | None = None,
) -> tuple[float, FaultProfile]:
    """Stiffness loss and loss shape of the pair carrying the faulty sun tooth.

    Parameters
    ----------
    gearset : PlanetaryGearSet
        The gear set.
    fault : SunToothFault
        The fault (its ``tooth`` only places it in time, see
        :meth:`PlanetaryGearSet.faulty_tooth_pitch_position`).
    n_points : int
        Samples along the engagement.
    fillet_foundation, root, bore_radius_ratio, center_distance_change
        As in :func:`.mesh_stiffness.pair_stiffness` (the loss is computed against the
        healthy pair of the same model).
    mesh_deflection : float
        Static mesh deflection along the line of action [m] (thickness fault): when it exceeds
        ``thickness_reduction`` the thinned flank shares the load in double contact too.
    spall_center_radius : float, optional
        Radius on the sun of the spall's centre [m]; the operating pitch radius by default.

    Returns
    -------
    stiffness_loss : float
        The peak fractional loss [-]: ``fault.stiffness_loss`` when given, else implied by the
        geometry (``thickness``, ``spall``; 1.0 where contact is lost).
    profile : FaultProfile
        ``w(u)``, max 1, zero outside the engagement.
    """
    if not isinstance(fault, SunToothFault):
        raise TypeError(f"fault must be a SunToothFault, got {type(fault).__name__}")
    if not (math.isfinite(mesh_deflection) and mesh_deflection >= 0):
        raise ValueError(f"mesh_deflection={mesh_deflection!r} m must be >= 0")
    if spall_center_radius is not None:
        sun = gearset.sun
        if not sun.base_radius < spall_center_radius <= sun.tip_radius_actual:
            raise ValueError(
                f"spall_center_radius={spall_center_radius!r} m must lie on the sun's involute "
                f"({sun.base_radius:.6g}, {sun.tip_radius_actual:.6g}]"
            )
    return _profile_cached(
        gearset,
        fault,
        int(n_points),
        bool(fillet_foundation),
        root,
        float(bore_radius_ratio),
        float(center_distance_change),
        float(mesh_deflection),
        None if spall_center_radius is None else float(spall_center_radius),
    )
