"""Sun eccentricity and the sun-planet mesh stiffness (Section 3.3, Eq. 14).

Two routes, both at the sun's rotation relative to the carrier ``theta_rel = (Z_r/Z_s) phi``
(``phi`` the carrier angle), with planet i at ``psi_i = 2 pi i / N`` in the carrier frame, so
the planets' modulations are ``360/N`` degrees apart:

``modulation`` (Eq. 14 as intended, the paper's typo corrected)
    ``k_i = k_t(u_i) (1 + depth sin(theta_rel - psi_i + phase))``. The paper prints
    ``k_ti sin(f_s + phi_i)``, which would make the stiffness change sign; the intent is a
    modulation of depth ``depth``. Written with ``(a, b) = depth (cos phase, sin phase)`` it is
    linear in (a, b) and smooth at zero depth: ``1 + a sin(x_i) + b cos(x_i)``,
    ``x_i = theta_rel - psi_i`` (:func:`modulation_factor`).
``geometric`` (beyond the paper)
    A sun centre offset ``e`` in direction ``phase`` of the sun's frame (carrier-frame angle
    ``theta_rel + phase``) moves the sun towards or away from each planet: to first order the
    centre distance of pair i changes by ``Delta a_i = -e cos(theta_rel + phase - psi_i)``
    (:func:`center_distance_changes`; it *shrinks* for the planet the offset points at, which
    compresses that mesh and stiffens it, as the paper's Fig. 6 says). The stiffness follows
    from the potential-energy method at the changed centre distance (operating pressure angle,
    pitch point and contact ratio all move), linearised as ``k(u) + Delta a_i dk/da(u)``
    (:func:`sun_planet_stiffness_derivative`) or evaluated directly for figures
    (:func:`eccentric_sun_planet_stiffness`).

Mesh position under a centre-distance change: ``u`` stays attached to the sun's rotation,
so the new curve (measured from the new pitch point) is shifted by ``r_bs (inv a_w' - inv
a_w)/p_b``. The pair also separates by ``Delta a sin(a_w)`` along the line of action (a
transmission error), which a stiffness-only model does not carry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .fourier import FourierSeries
from .geometry import PlanetaryGearSet, involute
from .mesh_stiffness import mesh_kinematics, mesh_stiffness_per_planet, pair_stiffness
from .parameters import SunEccentricity, SunToothFault

__all__ = [
    "StiffnessSensitivity",
    "center_distance_changes",
    "eccentric_sun_planet_stiffness",
    "modulation_factor",
    "sun_planet_stiffness_derivative",
    "sun_relative_angle",
]


def _trig(x):
    if isinstance(x, (int, float, np.ndarray, np.generic)):
        return np.sin, np.cos
    import casadi

    return casadi.sin, casadi.cos


def sun_relative_angle(gearset: PlanetaryGearSet, carrier_angle):
    """Sun rotation relative to the carrier, ``theta_rel = (Z_r / Z_s) phi`` [rad] (Eq. 17)."""
    return gearset.ring_teeth / gearset.sun_teeth * carrier_angle


def modulation_factor(theta_rel, planet_angle, a, b):
    """Eq. 14 as intended: ``1 + a sin(x) + b cos(x)``, ``x = theta_rel - psi_i`` [-].

    Parameters
    ----------
    theta_rel : float, ndarray or casadi expression
        Sun rotation relative to the carrier [rad].
    planet_angle : float
        psi_i, the planet's angle in the carrier frame [rad].
    a, b : float or casadi expression
        ``depth (cos phase, sin phase)`` [-] (:attr:`SunEccentricity.components`).

    Works on numpy values and on CasADi SX/MX symbols alike.
    """
    x = theta_rel - planet_angle
    sin, cos = _trig(x)
    return 1.0 + a * sin(x) + b * cos(x)


def center_distance_changes(theta_rel, planet_angle, a, b):
    """First-order change of sun-planet centre distance ``Delta a_i`` [m].

    ``-e cos(theta_rel + phase - psi_i) = -(a cos x - b sin x)`` with ``x = theta_rel - psi_i``
    and ``(a, b) = e (cos phase, sin phase)`` [m]: linear in (a, b), numpy or CasADi.
    """
    x = theta_rel - planet_angle
    sin, cos = _trig(x)
    return -(a * cos(x) - b * sin(x))


def _pitch_shift(gearset: PlanetaryGearSet, delta_a: float) -> float:
    nominal = mesh_kinematics(gearset, "sun_planet")
    changed = mesh_kinematics(gearset, "sun_planet", delta_a)
    d_inv = involute(changed.operating_pressure_angle) - involute(nominal.operating_pressure_angle)
    return gearset.sun.base_radius * d_inv / nominal.base_pitch


def _total_series(gearset, delta_a, n_harmonics, fillet_foundation, n_points) -> FourierSeries:
    pair = pair_stiffness(
        gearset,
        "sun_planet",
        n_points=n_points,
        fillet_foundation=fillet_foundation,
        center_distance_change=delta_a,
    )
    series = FourierSeries.from_piecewise(pair.curve, 1.0, n_harmonics)
    return series.shifted(_pitch_shift(gearset, delta_a))


@dataclass(frozen=True)
class StiffnessSensitivity:
    """``dk/da``: sensitivity of the total sun-planet mesh stiffness to its centre distance.

    ``k`` jumps where a pair enters or leaves contact and the centre distance moves those
    edges, so pointwise ``dk/da`` holds delta functions there. The sensitivity is therefore
    kept as the difference of the exact Fourier series of the perturbed meshes (smooth in
    ``Delta a``), band-limited to ``n_harmonics``; calling it evaluates that series.

    Attributes
    ----------
    series : FourierSeries
        ``dk/da`` over one mesh cycle (period 1 in u) [N/m per m].
    step : float
        Central-difference step in the centre distance [m].
    """

    series: FourierSeries
    step: float

    def __call__(self, u) -> np.ndarray:
        """``dk/da`` at mesh positions ``u`` [N/m^2] (numpy)."""
        return self.series(u)


def sun_planet_stiffness_derivative(
    gearset: PlanetaryGearSet,
    *,
    fillet_foundation: bool = False,
    step: float = 5e-7,
    n_harmonics: int = 64,
    n_points: int = 201,
) -> StiffnessSensitivity:
    """``dk/da(u)`` of the total sun-planet mesh stiffness by central differences.

    ``(k(u; a + h) - k(u; a - h)) / (2 h)`` from :func:`.mesh_stiffness.pair_stiffness` with
    ``center_distance_change = +-h``, each as its exact Fourier series (jumps placed exactly,
    mesh position attached to the sun's rotation). The model then uses
    ``k(u) + Delta a_i dk/da(u)``.

    Parameters
    ----------
    gearset : PlanetaryGearSet
        The gear set.
    fillet_foundation : bool
        As in :func:`.mesh_stiffness.pair_stiffness`.
    step : float
        h [m]; second-order accurate in h. A contact edge moves by ``1/(p_b sin a_w)`` mesh
        cycles per metre (660 /m for Table 1), so harmonic n needs ``2 pi n 660 h << 1``:
        the default 0.5 um keeps harmonic 64 within 0.3 %.
    n_harmonics : int
        Harmonics of the mesh frequency kept in the band-limited derivative.
    n_points : int
        Samples of each perturbed pair curve.
    """
    if not (math.isfinite(step) and step > 0):
        raise ValueError(f"step={step!r} m must be > 0")
    if int(n_harmonics) != n_harmonics or n_harmonics < 1:
        raise ValueError(f"n_harmonics={n_harmonics!r} must be a positive integer")
    plus = _total_series(gearset, step, int(n_harmonics), fillet_foundation, n_points)
    minus = _total_series(gearset, -step, int(n_harmonics), fillet_foundation, n_points)
    return StiffnessSensitivity((plus - minus).scaled(0.5 / step), float(step))


def eccentric_sun_planet_stiffness(
    gearset: PlanetaryGearSet,
    carrier_angle,
    eccentricity: SunEccentricity,
    *,
    fault: SunToothFault | None = None,
    fillet_foundation: bool = False,
    levels: int = 9,
) -> np.ndarray:
    """Sun-planet mesh stiffness of every planet with an eccentric (and faulty) sun [N/m].

    ``modulation`` and ``both``: the healthy or faulty stiffness times
    :func:`modulation_factor`; ``transmission_error``: unchanged (its excitation is a
    displacement, not a stiffness).
    ``geometric``: the stiffness recomputed at ``levels`` centre distances spanning
    ``+-eccentricity`` and interpolated linearly in ``Delta a_i(phi)`` (no linearisation of
    the contact edges), plus the fault's change at the nominal centre distance.

    Returns
    -------
    ndarray, shape (N, len(phi)) (Figs. 7-8)
    """
    g = gearset
    phi = np.atleast_1d(np.asarray(carrier_angle, dtype=float))
    theta = sun_relative_angle(g, phi)
    base = mesh_stiffness_per_planet(
        g, "sun_planet", phi, fault=fault, fillet_foundation=fillet_foundation
    )
    if eccentricity.model == "transmission_error":
        return base  # a displacement excitation: the stiffness is the healthy or faulty one
    if eccentricity.model in ("modulation", "both"):
        a, b = eccentricity.components
        factors = [modulation_factor(theta, psi, a, b) for psi in g.planet_angles]
        return base * np.asarray(factors)
    e = eccentricity.eccentricity
    healthy = mesh_stiffness_per_planet(g, "sun_planet", phi, fillet_foundation=fillet_foundation)
    if e == 0:
        return base
    a_m, b_m = e * math.cos(eccentricity.phase), e * math.sin(eccentricity.phase)
    grid = np.linspace(-e, e, max(int(levels), 2))
    cycles = g.ring_teeth * phi / (2.0 * np.pi)
    out = np.empty_like(base)
    for i, psi in enumerate(g.planet_angles):
        u = cycles + g.sun_planet_phases[i]
        table = np.array(
            [
                pair_stiffness(
                    g, "sun_planet", fillet_foundation=fillet_foundation, center_distance_change=d
                ).mesh_total(u - _pitch_shift(g, d))
                for d in grid
            ]
        )
        delta = center_distance_changes(theta, psi, a_m, b_m)
        position = np.clip((delta + e) / (2 * e) * (grid.size - 1), 0, grid.size - 1)
        low = np.minimum(np.floor(position).astype(int), grid.size - 2)
        frac = position - low
        columns = np.arange(u.size)
        value = (1 - frac) * table[low, columns] + frac * table[low + 1, columns]
        out[i] = value + (base[i] - healthy[i])
    return out
