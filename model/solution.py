"""What a simulation returns: the record on the encoder's grid, and the periodic orbit.

:class:`Solution` holds every body's angle and speed on the carrier-angle grid with the mesh
forces, and observes the carrier as its encoder does (:meth:`Solution.carrier_pulse_times`,
:attr:`Solution.carrier_ias`); :class:`PeriodicOrbit` the orbit's start and Floquet multipliers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

__all__ = ["PeriodicOrbit", "Solution"]

#: A multiplier this close to the unit circle is marginal (a rigid-body or undamped mode).
_MARGINAL = 1e-4


@dataclass(frozen=True)
class PeriodicOrbit:
    """The periodic steady state over one excitation period.

    Attributes
    ----------
    initial_state : ndarray (2n,)
        Scaled state on the orbit at phi = 0.
    floquet_multipliers : ndarray of complex (2n,)
        Eigenvalues of the monodromy matrix, sorted by decreasing modulus.
    period : float
        Excitation period [rad of carrier].
    seconds : float
        Wall time of the shooting solve [s].
    method : {'monodromy', 'magnus', 'forward'}
        ``monodromy``: every multiplier from the monodromy matrix integrated with the
        state (CVODES); ``magnus``: the same from a Magnus integrator, for large models
        (:mod:`planetias.model.monodromy`), the orbit corrected by one integrated period;
        ``forward``: the orbit by
        forward shooting and, as the only "multiplier", the contraction ratio of its last two
        corrections (an estimate of the largest modulus, limited by the tolerances).
    """

    initial_state: np.ndarray
    floquet_multipliers: np.ndarray
    period: float
    seconds: float
    method: str = "monodromy"

    @property
    def max_multiplier(self) -> float:
        """Largest Floquet multiplier modulus [-]; below 1 for a stable orbit."""
        return float(np.max(np.abs(self.floquet_multipliers)))

    @property
    def stable(self) -> bool:
        """True unless a multiplier lies outside the unit circle.

        A multiplier on the circle (an undamped model, a rigid-body mode) is marginal and
        counts as stable; see :attr:`marginal`. The tolerance is 1e-4, not the integrator's
        1e-8: a rigid-body mode is a double multiplier at 1 with a single eigenvector, and
        an error eps in such a Jordan block moves the eigenvalues by sqrt(eps).
        """
        return self.max_multiplier <= 1.0 + _MARGINAL

    @property
    def marginal(self) -> bool:
        """True when the largest multiplier lies on the unit circle (to 1e-4)."""
        return abs(self.max_multiplier - 1.0) <= _MARGINAL


@dataclass(frozen=True)
class Solution:
    """A simulated record on the encoder's equal-angle grid.

    Attributes
    ----------
    carrier_angle : ndarray (m,)
        Nominal carrier angle of each sample [rad], ``2 pi k / PPR``.
    time : ndarray (m,)
        Time of each sample [s].
    dofs : tuple of str
        Coordinate names.
    displacement : ndarray (n, m)
        Vibration coordinates about the rigid rotation [rad or m].
    velocity : ndarray (n, m)
        Their time derivatives at the samples [rad/s or m/s].
    ias : ndarray (n, m)
        Angular speed of every body in the fixed frame [rad/s]: the mean over each nominal
        line interval ``(phi_(k-1), phi_k]``, i.e. the rigid speed plus
        ``(q_k - q_(k-1)) / (t_k - t_(k-1))`` (pins: tangential velocity [m/s]). Sampling
        ``velocity`` instead would alias the mesh modes, at 10-25 kHz far above the
        encoder's Nyquist order, onto the record. The carrier's encoder measures between
        line crossings instead: :attr:`carrier_ias`.
    sun_mesh_force, ring_mesh_force : ndarray (N, m)
        Mesh forces, compression positive [N].
    orbit : PeriodicOrbit or None
        The periodic orbit the record started from.
    parameters : ndarray
        The parameter vector simulated.
    timings : dict
        Wall times [s] of the steps.
    """

    carrier_angle: np.ndarray
    time: np.ndarray
    dofs: tuple[str, ...]
    displacement: np.ndarray
    velocity: np.ndarray
    ias: np.ndarray
    sun_mesh_force: np.ndarray
    ring_mesh_force: np.ndarray
    orbit: PeriodicOrbit | None
    parameters: np.ndarray
    timings: dict = field(default_factory=dict)

    def body(self, name: str) -> np.ndarray:
        """IAS of one body [rad/s], e.g. ``'carrier'``."""
        return self.ias[self.dofs.index(name)]

    @cached_property
    def carrier_ias(self) -> np.ndarray:
        """Carrier IAS [rad/s] as the carrier's encoder measures it (elapsed-time method).

        Sample k is the line angle ``2 pi / PPR`` over the time between the crossings of
        lines k-1 and k (:meth:`carrier_pulse_times`): the signal ``planetias record`` ->
        ``diagnose`` analyses, so every command sees one observation model. The mean over
        the nominal line interval (``ias`` of the carrier) is off by about 11 % of the
        fluctuation on the paper's faulty set (``estimation/observation.py``): the lines
        cross a few per cent of a line away from the nominal angles. One value per sample,
        like ``carrier_angle``. On a periodic orbit of whole samples a period, the crossings
        outside the samples (line 0's; the last one's when the carrier lags) are those one
        period inside them; otherwise they are extrapolated (:meth:`_line_zero_time`).
        """
        phi = self.carrier_angle
        step = phi[1] - phi[0]
        omega_c = phi[-1] / self.time[-1]
        times = self.carrier_pulse_times()
        whole = None if self.orbit is None else self.orbit.period / step
        if whole is not None and abs(whole - round(whole)) < 1e-9 and 2 <= whole < times.size:
            # on the orbit, a crossing outside the samples is one a period inside them
            whole, shift = round(whole), self.orbit.period / omega_c
            times = times.copy()
            times[-1] = times[-1 - whole] + shift  # after the last sample if the carrier lags
            times[0] = times[whole] - shift  # before the first if it leads
            first = times[whole - 1] - shift
        else:
            first = self._line_zero_time(step, omega_c)
        speed = step / np.diff(np.concatenate([[first], times]))
        speed.flags.writeable = False  # computed once and shared: nobody may edit it
        return speed

    def _line_zero_time(self, step: float, omega_c: float) -> float:
        """When the line at ``carrier_angle[0] - step`` (0) passes, off the orbit [s].

        From the first interval, whose start ``theta_c(0)`` the interval mean (``ias``)
        holds exactly and whose rate there is the parabola's through ``theta_c(0)``,
        ``theta_c(phi_1)`` and the rate at ``phi_1``: 4e-3 rad/s off (10 % of the
        fluctuation) on the paper's faulty set, in that one sample; the last sample's
        crossing is extrapolated likewise (:func:`_hermite`). On a periodic orbit of whole
        samples a period both ends are exact (:attr:`carrier_ias`).
        """
        c = self.dofs.index("carrier")
        start = self.carrier_angle[0] - step
        theta1, rate1 = self.displacement[c, 0], self.velocity[c, 0] / omega_c
        theta0 = theta1 - (self.ias[c, 0] - omega_c) * step / omega_c
        rate0 = 2.0 * (theta1 - theta0) / step - rate1
        nodes = np.array([start, self.carrier_angle[0]])
        values, rates = np.array([theta0, theta1]), np.array([rate0, rate1])
        crossing = np.array([start - theta0])
        for _ in range(3):
            theta_at, rate_at = _hermite(crossing, nodes, values, rates)
            crossing = crossing - (crossing + theta_at - start) / (1.0 + rate_at)
        return float(crossing[0] / omega_c)

    @property
    def carrier_ias_fluctuation(self) -> np.ndarray:
        """Carrier IAS with its mean removed [rad/s] (Fig. 9)."""
        w = self.carrier_ias
        return w - w.mean()

    def carrier_pulse_times(self) -> np.ndarray:
        """Ideal rising-edge times of the carrier encoder's lines [s].

        Line k passes when the carrier's actual angle ``phi + theta_c(phi)`` reaches
        ``2 pi k / PPR``; the samples are at the nominal angles ``phi_k = 2 pi k / PPR``, so
        the crossing is at ``phi_k - theta_c`` to first order, refined by Newton steps on the
        cubic Hermite interpolant of ``theta_c`` and its rate ``d theta_c / d phi`` (both
        known at every sample). The crossing sits a few per cent of a line from a sample and
        ``theta_c`` carries content up to the encoder's Nyquist order, so a linear
        interpolant there puts the IAS off by 5.8e-3 rad/s rms on the paper's faulty set
        (13 % of its fluctuation), the Hermite one by 2.0e-4 (0.5 %; measured against crossings
        on a 32 times finer grid). Time is ``phi / Omega_c``; the first sample's line is k = 1.
        """
        c = self.dofs.index("carrier")
        theta = self.displacement[c]
        phi = self.carrier_angle
        omega_c = phi[-1] / self.time[-1]
        rate = self.velocity[c] / omega_c  # d theta_c / d phi
        crossing = phi - theta
        for _ in range(2):
            theta_at, rate_at = _hermite(crossing, phi, theta, rate)
            crossing = crossing - (crossing + theta_at - phi) / (1.0 + rate_at)
        return crossing / omega_c

    def contact_loss(self) -> list[dict]:
        """Where a mesh force goes negative (loss of contact): mesh, planet, first angle."""
        events = []
        for mesh, forces in (
            ("sun_planet", self.sun_mesh_force),
            ("ring_planet", self.ring_mesh_force),
        ):
            for i, f in enumerate(forces):
                negative = np.flatnonzero(f < 0.0)
                if negative.size:
                    events.append(
                        {
                            "mesh": mesh,
                            "planet": i + 1,
                            "carrier_angle_rad": float(self.carrier_angle[negative[0]]),
                            "samples": int(negative.size),
                            "min_force_N": float(f.min()),
                        }
                    )
        return events


def _hermite(x, xp, fp, dp):
    """Cubic Hermite interpolant of ``fp`` (slopes ``dp``) at ``x``, and its slope.

    Beyond the ends it extrapolates along the end sample's tangent: a line crossing near
    the record's last sample can fall after it (the carrier lags its nominal angle under
    load), and clamping there would put that pulse off by the lag.
    """
    x = np.asarray(x, dtype=float)
    k = np.clip(np.searchsorted(xp, x) - 1, 0, xp.size - 2)
    h = xp[k + 1] - xp[k]
    s = (x - xp[k]) / h
    s2, s3 = s * s, s * s * s
    h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
    value = h00 * fp[k] + h10 * h * dp[k] + h01 * fp[k + 1] + h11 * h * dp[k + 1]
    d00, d10, d01, d11 = 6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s
    slope = (d00 * fp[k] + d01 * fp[k + 1]) / h + d10 * dp[k] + d11 * dp[k + 1]
    for outside, end in ((x < xp[0], 0), (x > xp[-1], -1)):
        if outside.any():
            value[outside] = fp[end] + (x[outside] - xp[end]) * dp[end]
            slope[outside] = dp[end]
    return value, slope
