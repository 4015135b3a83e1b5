"""What the carrier encoder measures of the model: the elapsed-time IAS of each line interval.

Line ``k`` of the encoder sits at the carrier angle ``alpha_k + alpha_0`` with
``alpha_k = 2 pi k / PPR`` and ``alpha_0`` the encoder's angular offset from the model's zero
(sun tooth 0 at planet 0's pitch point) [rad]. It passes when the carrier's actual angle
``phi + theta_c(phi)`` reaches that angle, at the nominal angle ``phi*_k`` solving
``phi*_k = alpha_k + alpha_0 - theta_c(phi*_k)``, and at the time ``t_k = phi*_k / Omega_c``.
The elapsed-time IAS of the interval ending at line k is ``(2 pi/PPR) / (t_k - t_(k-1))``.

The states are evaluated on the grid ``g_k = alpha_k + alpha_0 - theta_ref`` with
``theta_ref`` the carrier's static twist at the reference load, so that the crossing is a
small correction ``phi*_k = g_k + eps_k`` with one Newton step,
``eps_k = (theta_ref - theta_c(g_k)) / (1 + theta_c'(g_k))`` (``theta_c' = d theta_c/d phi``
from the velocity state). Why not the interval mean at the nominal angles ``alpha_k``
(``Omega_c + (theta_c(alpha_k) - theta_c(alpha_(k-1))) Omega_c PPR / (2 pi)``): the static
twist moves every line interval by ``theta_ref`` (-8.9e-5 rad, 3.5 % of an interval, for the
paper's set), and the carrier IAS carries content near and above the encoder's Nyquist order
(mesh harmonics up to 15 x 84 orders), so the shift changes the interval means by 5.4e-3 rad/s
rms (11 % of the IAS fluctuation). On the shifted grid with the Newton step the model agrees
with line crossings found on a 64-times finer integration to 1.1e-5 rad/s rms (2.3e-4 without
the step). See docs/performance.md, section 3.
"""

from __future__ import annotations

import math

import numpy as np

from planetias.model.dynamics import PARAMETER_INDEX

__all__ = ["EncoderObservation"]


class EncoderObservation:
    """The carrier encoder's view of a :class:`~planetias.model.dynamics.PlanetaryModel`.

    Parameters
    ----------
    model : PlanetaryModel
        The symbolic model (its scaling and static state are used).
    ppr : int
        Encoder lines per carrier revolution [-].
    """

    def __init__(self, model, ppr: int):
        if isinstance(ppr, bool) or int(ppr) != ppr or ppr < 16:
            raise ValueError(f"ppr={ppr!r} must be an integer >= 16")
        self.model = model
        self.ppr = int(ppr)
        self.step = 2.0 * math.pi / self.ppr
        self.carrier = model.dofs.index("carrier")
        self.n_coordinates = len(model.dofs)
        self.displacement_scale = float(model.q_ref[self.carrier])
        self.velocity_scale = float(model.omega_ref * model.q_ref[self.carrier])
        self.reference_twist = float(model.static_state().deflection[self.carrier])
        self._rate_derivative: dict = {}
        self._gradient: dict = {}

    def carrier_rate_derivative(self, states: np.ndarray, p: np.ndarray, angles) -> np.ndarray:
        """``d x_v / d phi`` of the carrier's scaled velocity state at grid ``angles`` [-].

        The row of the model's right-hand side that the second-order line crossing needs
        (:meth:`second_order_shift`), evaluated on ``states`` (2n, m) at the angles (m,) [rad]
        with the model parameters ``p``.
        """
        angles = np.asarray(angles, dtype=float)
        size = angles.size
        if size not in self._rate_derivative:
            import casadi as ca

            s = self.model.symbols
            row = self.model.rhs_expression[self.carrier_rows()[1]]
            f = ca.Function("carrier_rate_derivative", [s["phi"], s["x"], s["p"]], [row])
            if len(self._rate_derivative) > 16:
                self._rate_derivative.clear()
            self._rate_derivative[size] = f.map(size)
        out = self._rate_derivative[size](angles[None, :], states, np.asarray(p, dtype=float))
        return np.asarray(out.full()).ravel()

    def grid_offset(self, encoder_offset: float) -> float:
        """Offset of the state grid from the nominal line angles, ``alpha_0 - theta_ref`` [rad]."""
        return float(encoder_offset) - self.reference_twist

    def carrier_rows(self) -> tuple[int, int]:
        """Indices of the carrier's displacement and velocity in the scaled state."""
        return self.carrier, self.n_coordinates + self.carrier

    def crossing_shift(
        self, states: np.ndarray, carrier_speed: float, rate_derivative: np.ndarray | None = None
    ) -> np.ndarray:
        """``eps_k``: line crossings relative to the state grid [rad of carrier].

        Parameters
        ----------
        states : ndarray (2n, m)
            Scaled states on the grid ``g_k``.
        carrier_speed : float
            Nominal carrier speed Omega_c [rad/s].
        rate_derivative : ndarray (m,), optional
            ``d x_v / d phi`` of the carrier's scaled velocity state on the grid (the model's
            right-hand side): adds the second-order term of the crossing (see
            :meth:`second_order_shift`).
        """
        i, j = self.carrier_rows()
        theta = self.displacement_scale * states[i]
        rate = self.velocity_scale * states[j] / carrier_speed
        eps = (self.reference_twist - theta) / (1.0 + rate)
        if rate_derivative is None:
            return eps
        return eps + self.second_order_shift(eps, rate, rate_derivative, carrier_speed)

    def second_order_shift(self, eps, rate, rate_derivative, carrier_speed) -> np.ndarray:
        """The crossing's second-order correction ``-theta_c'' eps^2 / (2 (1 + theta_c'))``.

        From ``eps = theta_ref - theta_c(g + eps)`` expanded to second order in ``eps``, with
        ``theta_c'' = d^2 theta_c / d phi^2`` from the right-hand side. On the paper's faulty
        set it moves the IAS by 1.5e-6 rad/s rms and brings the model within 5.7e-7 rad/s
        rms of crossings found on a 16-times finer grid (1.7e-6 with the first order alone);
        the third-order remainder is about a tenth of it (``eps`` times the highest order's
        wavenumber, 0.11). Measured on paper/sun_fault, December 2026.
        """
        curvature = self.velocity_scale * np.asarray(rate_derivative) / carrier_speed
        return -0.5 * curvature * eps**2 / (1.0 + rate)

    def ias(
        self, states: np.ndarray, carrier_speed: float, rate_derivative: np.ndarray | None = None
    ) -> np.ndarray:
        """Elapsed-time IAS of the m - 1 line intervals between m grid states [rad/s].

        ``rate_derivative`` as in :meth:`crossing_shift` (second-order crossings).
        """
        eps = self.crossing_shift(states, carrier_speed, rate_derivative)
        return self.step * carrier_speed / (self.step + np.diff(eps))

    def _crossing_function(self, size: int):
        """``(eps, d eps / d x)`` of the second-order crossing, mapped over ``size`` points."""
        if size not in self._gradient:
            import casadi as ca

            s = self.model.symbols
            x, p = s["x"], s["p"]
            i, j = self.carrier_rows()
            speed = p[PARAMETER_INDEX["input_speed"]] / self.model.ratio
            theta = self.displacement_scale * x[i]
            rate = self.velocity_scale * x[j] / speed
            curvature = self.velocity_scale * self.model.rhs_expression[j] / speed
            first = (self.reference_twist - theta) / (1.0 + rate)
            eps = first - 0.5 * curvature * first**2 / (1.0 + rate)
            f = ca.Function("crossing", [s["phi"], x, p], [eps, ca.jacobian(eps, x)])
            if len(self._gradient) > 16:
                self._gradient.clear()
            self._gradient[size] = f.map(size)
        return self._gradient[size]

    def ias_state_gradients(self, states: np.ndarray, p: np.ndarray, angles):
        """Derivatives of the second-order :meth:`ias` with respect to every scaled state.

        Parameters
        ----------
        states : ndarray (2n, m)
            Scaled states on the grid.
        p : ndarray
            Model parameters.
        angles : ndarray (m,)
            The grid's angles [rad].

        Returns
        -------
        g_end, g_start : ndarray (2n, m - 1)
            ``d y_k / d x`` at the interval's end state (index k) and at its start state
            (index k - 1) [rad/s per unit scaled state].
        """
        angles = np.asarray(angles, dtype=float)
        eps, grad = self._crossing_function(angles.size)(angles[None, :], states, p)
        eps = np.asarray(eps.full()).ravel()
        grad = np.asarray(grad.full()).reshape(angles.size, -1).T  # (2n, m)
        speed = float(p[PARAMETER_INDEX["input_speed"]]) / self.model.ratio
        y = self.step * speed / (self.step + np.diff(eps))
        dy_deps = -(y**2) / (self.step * speed)  # d y_k / d eps_k (and minus at k - 1)
        return dy_deps * grad[:, 1:], -dy_deps * grad[:, :-1]

    def pulse_times(
        self,
        states: np.ndarray,
        grid: np.ndarray,
        carrier_speed: float,
        rate_derivative: np.ndarray | None = None,
    ) -> np.ndarray:
        """Rising-edge times of the lines whose grid angles are ``grid`` [s].

        ``t_k = (g_k + eps_k) / Omega_c`` with ``grid`` the state grid ``g_k`` [rad];
        ``rate_derivative`` as in :meth:`crossing_shift`.
        """
        eps = self.crossing_shift(states, carrier_speed, rate_derivative)
        return (np.asarray(grid) + eps) / carrier_speed
