"""The equations as an affine form in a few scalar excitations, evaluated in numpy.

The scaled equations of :class:`~planetias.model.dynamics.PlanetaryModel` are linear in the
state, and every dependence on the carrier angle comes through the 2N mesh stiffnesses
``k_m(phi)`` and, for an offset sun, the N transmission errors ``e_i(phi)`` and their rates
``r_i(phi)``:

``dx/dphi = A(phi) x + b(phi)``, with
``A = A_0 + sum_m k_m B_m`` and ``b = b_0 + sum_i k_i e_i b_K,i + sum_i r_i b_D,i``

(``k_i e_i`` the sun meshes' stiffness times their error; ``A_0, B_m, b_0, b_K, b_D`` depend on
the speed, the load, the damping ratio and the mesh stiffness factor only). The parts are exact
coefficients of the same symbolic equations, obtained by differentiation with the excitations
made symbols, and so are their derivatives with respect to the parameter vector. The scalar
excitations come from :meth:`.excitation.MeshExcitation.model_values` and
:func:`.dynamics.sun_transmission_errors`, the model's own formulas in numpy.

This is what a fixed-step discretisation needs at its nodes (:mod:`.collocation`): the state
matrix and forcing at thousands of angles for the cost of a few array operations, and their
derivatives with respect to every parameter without differencing anything.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .dynamics import PARAMETER_INDEX, sun_transmission_errors
from .structure import structure_pieces, structure_vector

__all__ = [
    "ANGLE",
    "STATE",
    "AffineForm",
    "AffineParts",
    "ExcitationDirection",
    "Excitations",
    "PartsDirection",
    "StiffnessDirection",
    "SumDirection",
]

ANGLE = "phi"
"""The direction that moves every angle (the grid, hence the encoder offset)."""

STATE = "state"
"""A direction that moves the states alone (an initial state): no explicit change."""

_OFFSET_DIRECTIONS = ("eccentricity_offset_a", "eccentricity_offset_b")


@dataclass(frozen=True)
class StiffnessDirection:
    """A direction of change given by the mesh stiffnesses it moves.

    Attributes
    ----------
    name : str
    dk : callable
        ``dk(phi) -> (2N, m)``: change of each mesh stiffness at the angles [N/m per unit].
    """

    name: str
    dk: object


@dataclass(frozen=True)
class AffineParts:
    """The angle-independent coefficients of the affine form at one parameter vector.

    Attributes
    ----------
    a0 : ndarray (2n, 2n)
    b_k : ndarray (2N, 2n, 2n)
        Slope of the state matrix in each mesh stiffness [per N/m].
    b0 : ndarray (2n,)
    b_error : ndarray (N, 2n)
        Slope of the forcing in ``k_i e_i`` of each sun mesh [per N].
    b_rate : ndarray (N, 2n)
        Slope of the forcing in ``r_i`` [per m/s].
    """

    a0: np.ndarray
    b_k: np.ndarray
    b0: np.ndarray
    b_error: np.ndarray
    b_rate: np.ndarray


@dataclass
class Excitations:
    """The scalar excitations at m angles, with their derivatives.

    Attributes
    ----------
    phi : ndarray (m,)
        The angles [rad].
    omega_c : float
        Nominal carrier speed [rad/s].
    k : ndarray (2N, m)
        Mesh stiffnesses [N/m] (before the mesh stiffness factor).
    error, rate : ndarray (N, m) or None
        Transmission errors [m] and their rates [m/s] of the sun meshes (None: zero).
    dk : dict of str -> ndarray (2N, m)
        ``d k / d`` parameter, for the parameters that move it, and ``'phi'``.
    derror, drate : dict of str -> ndarray (N, m)
        The same for the errors and rates (filled by :meth:`AffineForm.error_terms`).
    """

    phi: np.ndarray
    omega_c: float
    k: np.ndarray
    error: np.ndarray | None
    rate: np.ndarray | None
    dk: dict
    derror: dict
    drate: dict


@dataclass(frozen=True)
class PartsDirection:
    """A direction of change given by the change of the affine parts themselves (a
    structural value's, :meth:`AffineForm.structure_direction`).

    Attributes
    ----------
    name : str
    change : AffineParts
        ``d parts / d`` direction, at the parameters it was made at.
    """

    name: str
    change: AffineParts


@dataclass(frozen=True)
class ExcitationDirection:
    """A direction of change given by what it does to every scalar excitation.

    Attributes
    ----------
    name : str
    changes : callable
        ``changes(phi) -> (dk, de, dr)``: the change of each mesh stiffness (2N, m) [N/m],
        of each sun mesh's transmission error and of its rate (N, m) [m, m/s] per unit of
        the direction, None where one does not move.
    """

    name: str
    changes: object


@dataclass(frozen=True)
class SumDirection:
    """A direction that is the sum of others (a value that moves the structure and the
    excitations at once: a planet's position, :mod:`.planet_positions`).

    Attributes
    ----------
    name : str
    terms : tuple
        Directions of :meth:`AffineForm.change` (not parameter names).
    """

    name: str
    terms: tuple


def _along(derivative: AffineParts, j: int) -> AffineParts:
    """The parts' derivative along parameter ``j`` (the last axis picked)."""
    return AffineParts(
        derivative.a0[..., j],
        derivative.b_k[..., j],
        derivative.b0[..., j],
        derivative.b_error[..., j],
        derivative.b_rate[..., j],
    )


class AffineForm:
    """The affine form of one model's equations (see the module notes).

    Parameters
    ----------
    model : PlanetaryModel
    """

    def __init__(self, model):
        self.model = model
        s = model.symbols
        x, p, phi = s["x"], s["p"], s["phi"]
        planets = model.balance.sun_deflection.shape[0]
        self.planets = planets
        k = ca.SX.sym("k", 2 * planets)
        e = ca.SX.sym("e", planets)
        r = ca.SX.sym("r", planets)
        self.structure = structure_vector(model)
        st = ca.SX.sym("s", self.structure.size)
        dx, _, _ = model._equations(
            phi,
            x,
            p,
            list(k[:planets].nz),
            list(k[planets:].nz),
            list(e.nz),
            list(r.nz),
            structure_pieces(model, st),
        )
        if ca.depends_on(dx, phi):
            raise ValueError("the equations depend on the angle beyond their excitations")
        n = model.n_states
        zero_x = ca.DM.zeros(n)
        a = ca.jacobian(dx, x)
        a0 = ca.substitute(a, k, ca.DM.zeros(2 * planets))
        b_k = ca.vertcat(*[ca.jacobian(a, k[m]) for m in range(2 * planets)])
        forcing = ca.substitute(dx, x, zero_x)
        b0 = ca.substitute(ca.substitute(ca.substitute(forcing, k, 0 * k), e, 0 * e), r, 0 * r)
        b_error = ca.vertcat(
            *[ca.jacobian(ca.jacobian(forcing, e[i]), k[i]) for i in range(planets)]
        )
        b_rate = ca.vertcat(*[ca.jacobian(forcing, r[i]) for i in range(planets)])
        flat = ca.vertcat(ca.reshape(a0, n * n, 1), b_k, b0, b_error, b_rate)
        if ca.depends_on(flat, ca.vertcat(x, k, e, r)):
            raise ValueError("the equations are not affine in the state and the excitations")
        self._parts = ca.Function("affine_parts", [p, st], [flat])
        self._parts_jacobian = ca.Function("affine_parts_jacobian", [p, st], [ca.jacobian(flat, p)])
        self._symbols = (p, st, flat)
        self._lazy: dict = {}  # shared by the copies of at_structure
        self._sizes = (n * n, 2 * planets * n * n, n, planets * n, planets * n)
        g = model.params.gearset
        self._rate = g.ring_teeth / g.sun_teeth
        # the parameters that move the transmission errors
        self._moving = _OFFSET_DIRECTIONS
        if model.params.options.dofs == "translational_torsional" and (
            model.excitation.eccentricity_model == "geometric"
        ):
            self._moving = (*_OFFSET_DIRECTIONS, "eccentricity_a", "eccentricity_b")
        self._line_angles = np.asarray(model.balance.sun_line_angles, dtype=float)

    def _split(self, flat: np.ndarray) -> AffineParts:
        n, planets = self.model.n_states, self.planets
        trailing = flat.shape[1:]
        pieces = np.split(flat, np.cumsum(self._sizes)[:-1], axis=0)
        # casadi vectorises column-major: entry (r, c) is element r + n c
        a0 = pieces[0].reshape((n, n, *trailing)).swapaxes(0, 1)
        b_k = pieces[1].reshape((2 * planets, n, n, *trailing)).swapaxes(1, 2)
        return AffineParts(
            a0,
            b_k,
            pieces[2].reshape((n, *trailing)),
            pieces[3].reshape((planets, n, *trailing)),
            pieces[4].reshape((planets, n, *trailing)),
        )

    def parts(self, p: np.ndarray) -> AffineParts:
        """The coefficients at the parameter vector ``p``."""
        return self._split(np.asarray(self._parts(p, self.structure).full()).ravel())

    def parts_derivative(self, p: np.ndarray) -> AffineParts:
        """Their derivatives with respect to ``p``: each array gains a last axis of len(p)."""
        return self._split(np.asarray(self._parts_jacobian(p, self.structure).full()))

    def at_structure(self, structure: np.ndarray) -> AffineForm:
        """The same form with the constant structure ``structure``
        (:func:`.structure.structure_vector` of the same coordinates): another gearbox of
        the same gear set, sharing the compiled functions."""
        structure = np.asarray(structure, dtype=float)
        if structure.shape != self.structure.shape:
            raise ValueError(f"structure of {structure.shape} entries, not {self.structure.shape}")
        other = copy.copy(self)
        other.structure = structure
        return other

    def at_model(self, model, structure: np.ndarray) -> AffineForm:
        """The same form for ``model``, a copy of this form's model on a gear set whose planets
        sit elsewhere (:func:`.planet_positions.form_at`), with its ``structure`` and the
        angles of its lines of action."""
        other = self.at_structure(structure)
        other.model = model
        other._line_angles = np.asarray(model.balance.sun_line_angles, dtype=float)
        return other

    def structure_direction(self, name: str, p: np.ndarray, ds: np.ndarray) -> PartsDirection:
        """The direction that moves the structure by ``ds`` (per unit of it), at ``p``."""
        if "structure" not in self._lazy:  # built when a structural direction first asks
            p_sym, st, flat = self._symbols
            self._lazy["structure"] = ca.Function(
                "affine_parts_structure", [p_sym, st], [ca.jacobian(flat, st)]
            )
        jac = self._lazy["structure"](p, self.structure)
        change = np.asarray(ca.mtimes(jac, ca.DM(np.asarray(ds, dtype=float))).full()).ravel()
        return PartsDirection(name, self._split(change))

    def excitations(self, phi, p: np.ndarray) -> Excitations:
        """The scalar excitations at the angles ``phi`` [rad] for parameters ``p``.

        ``dk`` holds ``stiffness_loss``, ``eccentricity_a``, ``eccentricity_b``,
        ``planet_fault_loss``, ``ring_fault_loss`` and ``phi`` (the teeth and the planet
        index are discrete: they are chosen, not differentiated);
        ``derror`` and ``drate`` the offset's components, ``input_speed`` (rates) and ``phi``.
        Without an offset the errors are None (zero), and their derivatives are computed only
        when a direction asks for them (:meth:`error_terms`).
        """
        model = self.model
        phi = np.atleast_1d(np.asarray(phi, dtype=float))
        pick = PARAMETER_INDEX
        values = model.excitation.model_values_of(phi, p)
        a_te, b_te = (float(v) for v in model.transmission_error_components(p))
        omega_c = float(p[pick["input_speed"]]) / model.ratio
        dk = {
            "stiffness_loss": values.d_loss,
            "eccentricity_a": values.d_ecc_a,
            "eccentricity_b": values.d_ecc_b,
            "planet_fault_loss": values.d_planet_loss,
            "ring_fault_loss": values.d_ring_loss,
            "phi": values.d_phi,
        }
        exc = Excitations(phi, omega_c, values.k, None, None, dk, {}, {})
        if a_te != 0.0 or b_te != 0.0:
            unit_a, unit_b = self._unit_errors(exc)
            exc.error = a_te * unit_a[0] + b_te * unit_b[0]
            exc.rate = a_te * unit_a[1] + b_te * unit_b[1]
            self._error_derivatives(exc, unit_a, unit_b)
        return exc

    def _unit_errors(self, exc: Excitations):
        trig = (np.sin, np.cos)
        angles, rate = self._line_angles, self._rate
        unit_a = sun_transmission_errors(exc.phi, 1.0, 0.0, exc.omega_c, angles, rate, trig)
        unit_b = sun_transmission_errors(exc.phi, 0.0, 1.0, exc.omega_c, angles, rate, trig)
        return tuple(np.array(v) for v in unit_a), tuple(np.array(v) for v in unit_b)

    def _error_derivatives(self, exc: Excitations, unit_a, unit_b) -> None:
        """Fill ``exc.derror`` and ``exc.drate`` (errors linear in the offset's components)."""
        for name in self._moving:
            unit = unit_a if name.endswith("_a") else unit_b
            exc.derror[name], exc.drate[name] = unit
        model = self.model
        if exc.error is not None:
            # d/dphi of a sin(x) + b cos(x) is rate (a cos x - b sin x): the rate over Omega_c
            exc.derror["phi"] = exc.rate / exc.omega_c
            exc.drate["phi"] = -(self._rate**2) * exc.omega_c * exc.error
            exc.drate["input_speed"] = exc.rate / (exc.omega_c * model.ratio)

    def error_terms(self, exc: Excitations, direction) -> tuple:
        """``(d error, d rate)`` along a parameter direction (None where they do not move)."""
        if direction not in exc.derror and exc.error is None and direction in self._moving:
            self._error_derivatives(exc, *self._unit_errors(exc))
        return exc.derror.get(direction), exc.drate.get(direction)

    def state_matrix(
        self, parts: AffineParts, exc: Excitations, rows=slice(None), cols=slice(None)
    ):
        """``A[rows, cols]`` at every angle of ``exc``: (m, rows, cols)."""
        block = parts.a0[rows, cols]
        slopes = parts.b_k[:, rows, cols].reshape(parts.b_k.shape[0], -1)
        return block[None] + (exc.k.T @ slopes).reshape(-1, *block.shape)

    def forcing(self, parts: AffineParts, exc: Excitations, rows=slice(None)) -> np.ndarray:
        """``b[rows]`` at every angle of ``exc``: (m, rows)."""
        n = self.planets
        out = np.broadcast_to(parts.b0[rows], (exc.k.shape[1], parts.b0[rows].size)).copy()
        if exc.error is not None:
            out += (exc.k[:n] * exc.error).T @ parts.b_error[:, rows]
            out += exc.rate.T @ parts.b_rate[:, rows]
        return out

    def mesh_products(self, parts: AffineParts, x: np.ndarray, rows=slice(None)) -> np.ndarray:
        """``B_m x`` at ``rows`` of every mesh m, states ``x`` (points, 2n): (2N, points, rows)."""
        return np.matmul(x[None], np.swapaxes(parts.b_k[:, rows], 1, 2))

    def change(
        self, direction, parts, parts_derivative, exc, phi, x, rows=slice(None), products=None
    ):
        """Change of ``A x + b`` at fixed states ``x`` (m, 2n) along a direction: (m, rows).

        Parameters
        ----------
        direction : str or StiffnessDirection
            A parameter name, :data:`ANGLE`, :data:`STATE` or a stiffness direction.
        parts, parts_derivative : AffineParts
            At the parameters, and their derivative (:meth:`parts_derivative`; unused for
            :data:`ANGLE` and stiffness directions).
        exc : Excitations
            At the angles ``phi`` (m,) of the states.
        rows : slice
            The rows wanted (e.g. the velocity rows).
        products : ndarray, optional
            :meth:`mesh_products` of ``x`` at ``rows`` (saves recomputing them per direction).
        """
        planets = self.planets
        m = x.shape[0]
        out = np.zeros((m, parts.b0[rows].size))
        if isinstance(direction, str) and direction == STATE:
            return out
        explicit = None
        if isinstance(direction, SumDirection):
            for term in direction.terms:
                out += self.change(term, parts, parts_derivative, exc, phi, x, rows, products)
            return out
        if isinstance(direction, ExcitationDirection):
            dk, de, dr = direction.changes(phi)
            j = None
        elif isinstance(direction, StiffnessDirection):
            dk, de, dr, j = np.asarray(direction.dk(phi)), None, None, None
        elif isinstance(direction, PartsDirection):
            dk, de, dr, j = None, None, None, None
            explicit = direction.change
        else:
            dk = exc.dk.get(direction)
            de, dr = self.error_terms(exc, direction)
            j = None if direction == ANGLE else PARAMETER_INDEX[direction]
        if dk is not None:
            if products is None:
                products = self.mesh_products(parts, x, rows)
            out += np.einsum("km,kmr->mr", dk, products)  # over the meshes
        if j is not None:
            explicit = _along(parts_derivative, j)
        if explicit is not None:
            d = explicit
            slopes = d.b_k[:, rows, :]
            if np.any(slopes):
                moved = np.matmul(x[None], np.swapaxes(slopes, 1, 2))
                out += np.einsum("km,kmr->mr", exc.k, moved)
            out += x @ d.a0[rows, :].T + d.b0[rows][None]
            if exc.error is not None:
                out += (exc.k[:planets] * exc.error).T @ d.b_error[:, rows]
                out += exc.rate.T @ d.b_rate[:, rows]
        product = 0.0
        if dk is not None and exc.error is not None:
            product = product + dk[:planets] * exc.error
        if de is not None:
            product = product + exc.k[:planets] * de
        if not np.isscalar(product):
            out += product.T @ parts.b_error[:, rows]
        if dr is not None:
            out += dr.T @ parts.b_rate[:, rows]
        return out

    def rhs(self, phi, x: np.ndarray, p: np.ndarray) -> np.ndarray:
        """``dx/dphi`` at angles ``phi`` (m,) and states ``x`` (2n, m): (2n, m)."""
        parts = self.parts(p)
        exc = self.excitations(phi, p)
        a = self.state_matrix(parts, exc)
        return (np.einsum("trc,ct->rt", a, x) + self.forcing(parts, exc).T).reshape(x.shape)
