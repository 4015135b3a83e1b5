"""The mesh stiffness evaluated in numpy at a set of carrier angles, with its derivatives.

The numeric twin of :meth:`.excitation.MeshExcitation.casadi_stiffness` (Section 3, Eqs.
13-14): the same expressions at the fixed-step discretisation's nodes, each fault's drop by
the same cubic B-spline, with the exact derivatives with respect to the losses, Eq. 14's
components and the carrier angle that the identification's sensitivities need. Mixed into
:class:`~.excitation.MeshExcitation`, whose series, pulses and positions it reads.

What no fitted value moves (the healthy series at the nodes, a tooth's pulse, Eq. 14's
``sin x`` and ``cos x``) is memoised per grid (:mod:`.node_memo`): the same expressions, to
the bit.
"""

from __future__ import annotations

import numpy as np

from .contact_floor import floor_and_slope
from .fourier import FourierSeries
from .mesh_values import MeshStiffnessValues
from .parameter_vector import PARAMETER_INDEX

__all__ = ["FAULT_PARAMETERS", "NodeStiffness", "planet_weight"]

#: Names of the fault parameters the excitation takes, after the four of the sun's.
FAULT_PARAMETERS = (
    "planet_fault_loss",
    "planet_fault_tooth",
    "planet_fault_planet",
    "ring_fault_loss",
    "ring_fault_tooth",
)


def planet_weight(planet, i: int, fmax, fabs):
    """``max(0, 1 - |planet - i|)``: 1 at planet i, 0 at the other integers [-]."""
    return fmax(0.0, 1.0 - fabs(planet - i))


class NodeStiffness:
    """The numeric mesh stiffness at nodes (mixed into :class:`.excitation.MeshExcitation`)."""

    def model_values(
        self,
        phi,
        stiffness_loss,
        ecc_a,
        ecc_b,
        fault_tooth,
        planet_loss=0.0,
        planet_tooth=0.0,
        planet_index=0.0,
        ring_loss=0.0,
        ring_tooth=0.0,
    ) -> MeshStiffnessValues:
        """The values of :meth:`casadi_stiffness` at carrier angles ``phi`` [rad], in numpy.

        The same expressions evaluated numerically (each fault's drop by the same cubic
        spline), with their exact derivatives: what the fixed-step discretisation of the
        identification evaluates at its nodes. Eq. 14's modulation only. The derivatives
        with respect to a planet's or the ring's loss are zero where :attr:`locations` does
        not hold them (the loss must then be zero).
        """
        if self.eccentricity_model != "modulation":
            raise ValueError(
                f"numeric mesh stiffness of the {self.eccentricity_model!r} eccentricity model "
                "is not available (the identification fits Eq. 14's modulation)"
            )
        with_planet, with_ring = self._check_losses(planet_loss, ring_loss)
        g = self.gearset
        phi = np.atleast_1d(np.asarray(phi, dtype=float))
        n = g.planets
        cycles_per_rad = g.ring_teeth / (2.0 * np.pi)
        rate = g.ring_teeth / g.sun_teeth
        out = np.zeros((7, 2 * n, phi.size))
        # every planet at once: (N, m) arrays; what no fitted value moves is memoised per
        # grid (:mod:`.node_memo`), the same expressions to the bit
        grid = self._node_memo.grid(phi)

        def memo(key, compute):
            return self._node_memo.get(grid, key, compute)

        u, ur = memo("mesh positions", lambda: self._mesh_positions(phi))
        value, slope = memo("sun series", lambda: _value_and_slope(self.sun_series, u))
        ring_k, ring_k_slope = memo("ring series", lambda: _value_and_slope(self.ring_series, ur))
        drop, drop_slope = memo(
            ("sun pulse", fault_tooth), lambda: self._sun_pulse_at(u, fault_tooth)
        )
        healthy = value - stiffness_loss * drop
        slope = slope - stiffness_loss * drop_slope
        planets = np.arange(n)[:, None]
        share = planet_weight(planet_index, planets, np.maximum, np.abs)
        planet_drop = ring_planet_drop = ring_drop = np.zeros_like(u)
        if with_planet:
            planet_drop, planet_slope, ring_planet_drop, ring_planet_slope = memo(
                ("planet pulses", planet_tooth),
                lambda: self._planet_pulses_at(u, ur, planet_tooth),
            )
            healthy = healthy - planet_loss * share * planet_drop
            slope = slope - planet_loss * share * planet_slope
            ring_k = ring_k - planet_loss * share * ring_planet_drop
            ring_k_slope = ring_k_slope - planet_loss * share * ring_planet_slope
        if with_ring:
            ring_drop, ring_drop_slope = memo(
                ("ring pulse", ring_tooth), lambda: self._ring_pulse_at(ur, ring_tooth)
            )
            ring_k = ring_k - ring_loss * ring_drop
            ring_k_slope = ring_k_slope - ring_loss * ring_drop_slope
        # the floor (:mod:`.contact_floor`), chained into every derivative
        healthy, bend = floor_and_slope(healthy, self.sun_floor)
        ring_k, ring_bend = floor_and_slope(ring_k, self.ring_floor)
        sin_x, cos_x = memo("modulation angle", lambda: self._modulation_sin_cos(phi))
        factor = 1.0 + ecc_a * sin_x + ecc_b * cos_x
        out[0, :n] = healthy * factor
        out[1, :n] = -drop * bend * factor
        out[2, :n] = healthy * sin_x
        out[3, :n] = healthy * cos_x
        out[4, :n] = cycles_per_rad * slope * bend * factor + healthy * rate * (
            ecc_a * cos_x - ecc_b * sin_x
        )
        out[5, :n] = -share * planet_drop * bend * factor
        out[0, n:] = ring_k
        out[4, n:] = cycles_per_rad * ring_k_slope * ring_bend
        if with_planet:
            out[5, n:] = -share * ring_planet_drop * ring_bend
        if with_ring:
            out[6, n:] = -ring_drop * ring_bend
        return MeshStiffnessValues(*out)

    def model_values_of(self, phi, p) -> MeshStiffnessValues:
        """:meth:`model_values` with its parameters taken from the vector ``p`` by name."""
        names = ("stiffness_loss", "eccentricity_a", "eccentricity_b", "fault_tooth")
        return self.model_values(
            phi, *(float(p[PARAMETER_INDEX[n]]) for n in (*names, *FAULT_PARAMETERS))
        )

    # -- the parameter-free parts of :meth:`model_values`, memoised per grid -------------------
    def _mesh_positions(self, phi):
        """Each planet's sun and ring mesh position at ``phi`` [mesh cycles], (N, m) each."""
        g = self.gearset
        mesh = g.ring_teeth / (2.0 * np.pi) * phi
        u = mesh[None, :] + np.asarray(g.sun_planet_phases)[:, None]
        ur = mesh[None, :] + np.asarray(g.ring_planet_phases)[:, None]
        return u, ur

    def _sun_pulse_at(self, u, fault_tooth):
        """The faulty sun pair's drop at unit loss and its slope [N/m, N/m per mesh cycle]."""
        zs = self.gearset.sun_teeth
        shifted = u + fault_tooth - self._faulty_offsets()[:, None] + zs / 2
        v = shifted - zs * np.floor(shifted / zs) - zs / 2
        return self.sun_pulse.bspline(v), self.sun_pulse.slope(v)

    def _planet_pulses_at(self, u, ur, planet_tooth):
        """The faulty planet tooth's drop and slope on its sun mesh, then on its ring mesh."""
        planets = np.arange(self.gearset.planets)[:, None]
        v_ps, v_pr, _ = self._planet_positions(planets, u, ur, planet_tooth, 0.0)
        pulse_s, pulse_r = (self.planet_pulses[m] for m in ("sun_planet", "ring_planet"))
        return (
            pulse_s.bspline(v_ps),
            pulse_s.slope(v_ps),
            pulse_r.bspline(v_pr),
            pulse_r.slope(v_pr),
        )

    def _ring_pulse_at(self, ur, ring_tooth):
        """The faulty ring tooth's drop at unit loss and its slope on every ring mesh."""
        planets = np.arange(self.gearset.planets)[:, None]
        _, _, v_r = self._planet_positions(planets, ur, ur, 0.0, ring_tooth)
        return self.ring_pulse.bspline(v_r), self.ring_pulse.slope(v_r)

    def _modulation_sin_cos(self, phi):
        """``sin x`` and ``cos x`` of Eq. 14's angle ``x = theta_rel - psi_i`` at ``phi``."""
        g = self.gearset
        rate = g.ring_teeth / g.sun_teeth
        x = rate * phi[None, :] - np.asarray(g.planet_angles)[:, None]
        return np.sin(x), np.cos(x)


def _value_and_slope(series: FourierSeries, x: np.ndarray):
    """A series and its derivative at ``x``, from one cosine and one sine of the angle."""
    angle = series.angular_frequency * x
    cos, sin = np.cos(angle), np.sin(angle)
    return series.casadi_from(cos, sin), series.derivative().casadi_from(cos, sin)
