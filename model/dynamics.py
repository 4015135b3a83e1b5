"""The planetary set as a symbolic CasADi model with the carrier angle as independent variable.

The equations ``M q'' + C q' + K(phi) q = T_load f`` of :mod:`planetias.model.torque_balance`
are written in the nominal carrier angle ``phi = Omega_c t`` [rad]: with ``d/dt = Omega_c
d/dphi``, the encoder's equal-angle grid is the output grid. The states are scaled to O(1)
by the static deflection ``q_ref`` at the mean mesh stiffness, and the velocities by
``omega_ref q_ref`` with ``omega_ref`` the highest natural frequency [rad/s]:
``x = [q/q_ref, (dq/dt)/(omega_ref q_ref)]``. That energy-like scaling makes the integrator's
error control weigh a fast mode's displacement and velocity alike; scaling the velocities by
the carrier speed instead makes it chase a high-frequency residue of the velocity that no
encoder can see (its line spacing averages the speed over 1/PPR of a turn), at ten times
the steps.

The symbolic parameters are named in :mod:`planetias.model.parameter_vector`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from .brake import BRAKE
from .excitation import MeshExcitation, build_excitation
from .fault_timing import excitation_lines, excitation_period, excitations_present
from .parameter_vector import PARAMETER_INDEX, PARAMETER_NAMES, condition_values
from .parameters import PlanetaryModelParameters
from .structure import own_structure
from .torque_balance import TorqueBalance, assemble_torque_balance

__all__ = [
    "PARAMETER_INDEX",
    "PARAMETER_NAMES",
    "PlanetaryModel",
    "StaticState",
    "sun_transmission_errors",
]


def sun_transmission_errors(phi, a, b, omega_c, line_angles, rate, trig):
    """The offset sun's transmission error on each sun mesh's line of action, and its rate.

    ``e_i = a sin(x_i) + b cos(x_i)`` [m] and ``de_i/dt = rate Omega_c (a cos(x_i) - b sin(x_i))``
    [m/s] with ``x_i = rate phi - beta_i`` (``rate = Z_r/Z_s``, ``beta_i`` the line angles);
    derived in :meth:`PlanetaryModel._sun_transmission_error`. One formula for the symbolic
    model and its numeric twin: ``trig = (sin, cos)`` of casadi or numpy.

    Returns
    -------
    error, error_rate : list
        One entry per sun mesh (arrays of the shape of ``phi`` for numpy input).
    """
    sin, cos = trig
    error, error_rate = [], []
    for angle in line_angles:
        x = rate * phi - float(angle)
        error.append(a * sin(x) + b * cos(x))
        error_rate.append(rate * omega_c * (a * cos(x) - b * sin(x)))
    return error, error_rate


@dataclass(frozen=True)
class StaticState:
    """Static equilibrium at the mean mesh stiffness.

    Attributes
    ----------
    deflection : ndarray (n,)
        Coordinates q [rad or m].
    sun_mesh_force, ring_mesh_force : ndarray (N,)
        Mesh forces, compression positive [N].
    shaft_torques : dict
        Torque carried by the sun shaft (from the motor), the ring support (to the housing)
        and the carrier shaft (to the load's shaft end) [N m].
    """

    deflection: np.ndarray
    sun_mesh_force: np.ndarray
    ring_mesh_force: np.ndarray
    shaft_torques: dict


class PlanetaryModel:
    """Immutable symbolic model of one scenario's planetary set.

    Parameters
    ----------
    params : PlanetaryModelParameters
        Everything physical, in SI.
    excitation : MeshExcitation, optional
        Mesh-stiffness excitation; built from ``params`` when omitted.
    fault_locations : sequence of {'sun', 'planet', 'ring'}, optional
        The tooth faults the symbolic model holds, whatever the scenario's condition: the
        sun's always; by default also those the condition gives. A model that is to fit or
        simulate a planet or ring fault its scenario does not have asks for it
        (``fault_locations=FAULT_LOCATIONS``); without them it is the model as it was, to the
        bit (:mod:`planetias.model.excitation`).

    Attributes
    ----------
    rhs : casadi.Function
        ``rhs(phi, x, p) -> dx/dphi``, the right-hand side with the carrier angle [rad] as
        independent variable, the scaled state x and the parameter vector p.
    """

    def __init__(
        self,
        params: PlanetaryModelParameters,
        excitation: MeshExcitation | None = None,
        *,
        symbolic: bool = True,
        fault_locations=None,
    ):
        self.params = params
        if fault_locations is not None:
            fault_locations = ("sun", *params.condition.faults, *fault_locations)
        self.excitation = excitation or build_excitation(
            params.gearset, params.stiffness, condition=params.condition, locations=fault_locations
        )
        self.balance: TorqueBalance = assemble_torque_balance(
            params, self.excitation.mean_sun_planet, self.excitation.mean_ring_planet
        )
        self.ratio = 1.0 + params.gearset.ring_teeth / params.gearset.sun_teeth
        self._inverse_mass = np.linalg.inv(self.balance.mass)
        self.load_per_torque = self._load_vector()
        self.q_ref = self._state_scale()
        self.omega_ref = self._frequency_scale()
        if symbolic:  # False: the numeric structure alone (planetias.model.structure)
            self._build()

    # -- parameters ------------------------------------------------------------------------
    @cached_property
    def nominal_parameters(self) -> np.ndarray:
        """Parameter vector of the scenario itself (see :data:`PARAMETER_NAMES`)."""
        op = self.params.operating
        values = {
            **condition_values(self.params.gearset, self.params.condition),
            "input_speed": op.input_speed,
            "load_torque": op.load_torque,
            "mesh_damping_ratio": self.params.damping.mesh,
            "mesh_stiffness_factor": self.params.stiffness.factor,
        }
        return np.array([values[name] for name in PARAMETER_NAMES])

    def parameter_vector(self, **values: float) -> np.ndarray:
        """Nominal parameters with some replaced by name, e.g. ``stiffness_loss=0.2``."""
        p = self.nominal_parameters.copy()
        for name, value in values.items():
            if name not in PARAMETER_NAMES:
                raise ValueError(f"parameter {name!r} is not one of {PARAMETER_NAMES}")
            p[PARAMETER_INDEX[name]] = value
        return self.check_parameters(p)

    @property
    def fault_locations(self) -> tuple[str, ...]:
        """The tooth faults the symbolic model holds ('sun' always, 'planet', 'ring')."""
        return self.excitation.locations

    def check_parameters(self, p: np.ndarray) -> np.ndarray:
        """``p`` itself; ValueError for a planet or ring loss the model does not hold."""
        for where in ("planet", "ring"):
            loss = float(p[PARAMETER_INDEX[f"{where}_fault_loss"]])
            if loss != 0.0 and where not in self.fault_locations:
                raise ValueError(
                    f"{where}_fault_loss={loss!r} but the model holds the faults "
                    f"{self.fault_locations} only: build it with fault_locations including "
                    f"{where!r}"
                )
        return p

    # -- sizes -----------------------------------------------------------------------------
    @property
    def dofs(self) -> tuple[str, ...]:
        """Names of the coordinates."""
        return self.balance.dofs

    @property
    def n_states(self) -> int:
        """Number of scaled states, twice the number of coordinates."""
        return 2 * self.balance.size

    @property
    def carrier_speed(self) -> float:
        """Nominal carrier speed Omega_in / n [rad/s] (Eq. 15)."""
        return self.params.operating.input_speed / self.ratio

    @property
    def excitation_period(self) -> float:
        """Carrier angle over which the scenario's excitation repeats [rad].

        :meth:`excitation_period_of` at the scenario's own parameters.
        """
        return self.excitation_period_of(self.nominal_parameters)

    def excitation_period_of(self, parameters: np.ndarray | None = None) -> float:
        """Carrier angle over which the excitation of ``parameters`` repeats [rad].

        The least common multiple of the revolutions relative to the carrier of the gears
        whose excitation is on (:func:`.fault_timing.excitations_present`,
        :func:`.fault_timing.excitation_period`): for Table 1 a quarter turn for a sun-fixed
        excitation or none, ``2 pi 31/84`` for a planet tooth, a turn for a ring tooth, 7.75
        turns for a planet tooth with a sun-fixed excitation.
        """
        p = self.nominal_parameters if parameters is None else parameters
        return excitation_period(self.params.gearset, **excitations_present(p))

    def excitation_lines(self, ppr: int, parameters: np.ndarray | None = None) -> int:
        """Encoder lines in one excitation period of ``parameters``; ValueError (with the
        shortest whole number of lines) when they are not whole (922.62 for a planet tooth of
        Table 1 at 2500 PPR)."""
        p = self.nominal_parameters if parameters is None else parameters
        return excitation_lines(self.params.gearset, ppr, **excitations_present(p))

    # -- statics ---------------------------------------------------------------------------
    def stiffness_matrix(self, sun_k, ring_k) -> np.ndarray:
        """``K`` for numeric mesh stiffnesses [row units per coordinate unit].

        With the rotating frame's terms (translational-torsional, ``gyroscopic``) it
        includes the centripetal softening at the nominal carrier speed.
        """
        k = self.balance.stiffness + self.balance.mesh_stiffness_matrix(sun_k, ring_k)
        if self.balance.centripetal_stiffness is not None:
            k = k + self.carrier_speed**2 * self.balance.centripetal_stiffness
        return k

    def centrifugal_force(self) -> np.ndarray:
        """Constant load of the rotating frame at the nominal carrier speed [row units]."""
        if self.balance.centrifugal_load is None:
            return np.zeros(self.balance.size)
        return self.carrier_speed**2 * self.balance.centrifugal_load

    def mean_stiffness_matrix(self) -> np.ndarray:
        """``K`` at the mean mesh stiffnesses."""
        n = self.params.gearset.planets
        return self.stiffness_matrix(
            [self.excitation.mean_sun_planet] * n, [self.excitation.mean_ring_planet] * n
        )

    def static_state(self, load_torque: float | None = None) -> StaticState:
        """Static equilibrium at the mean mesh stiffness (the torque balance of the variant)."""
        torque = self.params.operating.load_torque if load_torque is None else load_torque
        k = self.mean_stiffness_matrix()
        try:
            q = np.linalg.solve(k, torque * self.load_per_torque + self.centrifugal_force())
        except np.linalg.LinAlgError:
            raise ValueError(
                f"the {self.balance.name} model has no static equilibrium at the mean stiffness "
                "(free rigid-body mode): give the sun or carrier shaft a stiffness"
            ) from None
        return self._static_from_q(q)

    def _static_from_q(self, q: np.ndarray) -> StaticState:
        b = self.balance
        sun_force = self.excitation.mean_sun_planet * (b.sun_deflection @ q)
        ring_force = self.excitation.mean_ring_planet * (b.ring_deflection @ q)
        ring_force = b.ring_force_sign * ring_force  # Eq. 2's is extension-positive
        torques = self.shaft_torques(q[None, :])
        return StaticState(q, sun_force, ring_force, {k: float(v[0]) for k, v in torques.items()})

    def _shaft_matrix(self) -> np.ndarray:
        """The sun and carrier shaft springs alone (the diagonal entries they add)."""
        b = self.balance
        if b.shaft_stiffness is not None:
            return b.shaft_stiffness
        k = np.zeros_like(b.stiffness)
        for dof in ("sun", "carrier"):
            i = b.index(dof)
            k[i, i] = b.stiffness[i, i]
        return k

    def _load_vector(self) -> np.ndarray:
        """Generalised load per unit load torque, with the shafts' static twists [row units].

        The motor holds the commanded *speed* and the brake applies a *torque*; neither holds
        an angle, so in the static state the sun shaft carries exactly ``T_load/n`` and the
        carrier shaft exactly ``T_load``, whatever the gear set's compliance. The shaft ends
        therefore sit at the static deflection ``q*`` of the set loaded by those torques
        without its shafts (the minimum-norm one where a free set has a rigid-body mode), and
        the shaft springs act on the vibration about it: the load vector gains ``K_shaft q*``.
        """
        b = self.balance
        shafts = self._shaft_matrix()
        n = self.params.gearset.planets
        free = (
            b.stiffness
            - shafts
            + b.mesh_stiffness_matrix(
                [self.excitation.mean_sun_planet] * n, [self.excitation.mean_ring_planet] * n
            )
        )
        q_star = np.linalg.lstsq(free, b.load_per_torque, rcond=None)[0]
        return b.load_per_torque + shafts @ q_star

    def shaft_torques(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Torques in the shafts for coordinates ``q`` of shape (m, n) [N m].

        ``sun``: the torque the motor puts in, ``carrier``: the torque the load takes out,
        ``ring``: the torque the housing takes, each including its static part (``T_load/n``,
        ``T_load``, and the ring's share).
        """
        sh = self.params.shafts
        b = self.balance
        load = self.params.operating.load_torque
        prestress = load * (self.load_per_torque - b.load_per_torque)  # k q* per row
        radius = {"sun": 1.0, "carrier": 1.0}
        if b.force_rows:  # a row times its radius is a torque
            g = self.params.gearset
            radius = {"sun": g.sun.base_radius, "carrier": g.center_distance}
        shafts = self._shaft_matrix()
        spring = {}
        for dof in ("sun", "carrier"):
            i = b.index(dof)
            spring[dof] = radius[dof] * (prestress[i] - shafts[i, i] * q[:, i])
        # the paper's Eq. 4 puts T_out on the side of its spring: same sign as the load
        out_sign = 1.0 if b.force_rows else -1.0
        out = {
            "sun": load / self.ratio + spring["sun"],
            "carrier": load + out_sign * spring["carrier"],
        }
        if BRAKE in b.dofs:  # the shaft's twist between carrier and disc carries the load
            i, j = b.index("carrier"), b.index(BRAKE)
            twist = q[:, j] - q[:, i]
            out["carrier"] = b.load_per_torque[j] * b.stiffness[j, j] * twist
        if "ring" in b.dofs:
            out["ring"] = sh.ring.stiffness * q[:, b.index("ring")]
        return out

    def _state_scale(self) -> np.ndarray:
        try:
            q = self.static_state().deflection
        except ValueError:
            q = np.ones(self.balance.size)
        scale = np.abs(q)
        floor = 1e-3 * max(float(np.max(scale)), 1e-12)
        return np.maximum(scale, floor)

    def _frequency_scale(self) -> float:
        eig = np.linalg.eigvals(np.linalg.solve(self.balance.mass, self.mean_stiffness_matrix()))
        return float(np.sqrt(np.max(np.abs(eig))))

    # -- symbolic model --------------------------------------------------------------------
    def _build(self) -> None:
        n = self.balance.size
        phi = ca.SX.sym("phi")
        x = ca.SX.sym("x", 2 * n)
        p = ca.SX.sym("p", len(PARAMETER_NAMES))
        sun_k, ring_k = self.excitation.casadi_stiffness_of(phi, p)
        dx, sun_f, ring_f = self._equations(phi, x, p, sun_k, ring_k)
        self.symbols = {"phi": phi, "x": x, "p": p}
        self.rhs_expression = dx
        self.rhs = ca.Function("rhs", [phi, x, p], [dx], ["phi", "x", "p"], ["dx"])
        self.mesh_forces = ca.Function(
            "mesh_forces",
            [phi, x, p],
            [ca.vertcat(*sun_f), ca.vertcat(*ring_f)],
            ["phi", "x", "p"],
            ["sun_planet", "ring_planet"],
        )
        # the excitation's stiffness, before mesh_stiffness_factor (which _equations applies;
        # the monodromy's state-matrix slopes are per unit of these)
        self.mesh_stiffness = ca.Function(
            "mesh_stiffness",
            [phi, p],
            [ca.vertcat(*sun_k), ca.vertcat(*ring_k)],
            ["phi", "p"],
            ["sun_planet", "ring_planet"],
        )

    def _equations(self, phi, x, p, sun_k, ring_k, error=None, error_rate=None, structure=None):
        """Scaled right-hand side and mesh forces for given mesh-stiffness expressions.

        ``error`` and ``error_rate`` (one expression per sun mesh [m], [m/s]) replace the
        offset sun's transmission error of :meth:`_sun_transmission_error` when given (the
        affine form of :mod:`planetias.model.affine_form` makes them symbols); ``structure``
        (:func:`planetias.model.structure.structure_pieces`) replaces the model's constant
        matrices, so that their change is differentiated exactly too.
        """
        b = self.balance
        n = b.size
        if structure is None:
            structure = own_structure(self)
        st = structure
        speed, torque = p[PARAMETER_INDEX["input_speed"]], p[PARAMETER_INDEX["load_torque"]]
        xi_m = p[PARAMETER_INDEX["mesh_damping_ratio"]]
        factor = p[PARAMETER_INDEX["mesh_stiffness_factor"]]
        sun_k = [factor * k for k in sun_k]
        ring_k = [factor * k for k in ring_k]
        omega_c = speed / self.ratio
        q_ref = ca.DM(self.q_ref)
        q = q_ref * x[:n]
        qdot = self.omega_ref * q_ref * x[n:]  # dq/dt
        force = torque * st["load_per_torque"]
        force = force - ca.mtimes(st["stiffness"], q) - ca.mtimes(st["damping"], qdot)
        if b.gyroscopic is not None:  # the rotating carrier frame (translational model)
            force = force - omega_c * ca.mtimes(st["gyroscopic"], qdot)
            force = force - omega_c**2 * ca.mtimes(st["centripetal_stiffness"], q)
            force = force + omega_c**2 * st["centrifugal_load"]
        if error is None:
            error, error_rate = self._sun_transmission_error(phi, p, omega_c)
        sun_f, ring_f = [], []
        for i in range(b.sun_deflection.shape[0]):
            gs, gr = st["sun_deflection"][i, :].T, st["ring_deflection"][i, :].T
            fs = sun_k[i] * (ca.dot(gs, q) + error[i]) + xi_m * st["sun_planet_damping"] * (
                ca.dot(gs, qdot) + error_rate[i]
            )
            fr = ring_k[i] * ca.dot(gr, q) + xi_m * st["ring_planet_damping"] * ca.dot(gr, qdot)
            force = force - st["sun_force"][i, :].T * fs - st["ring_force"][i, :].T * fr
            sun_f.append(fs)
            ring_f.append(b.ring_force_sign * fr)
        qddot = ca.mtimes(st["inverse_mass"], force)
        # d/dphi = (1/Omega_c) d/dt on both halves of the scaled state
        dx = ca.vertcat(
            (self.omega_ref / omega_c) * x[n:], qddot / (omega_c * self.omega_ref * q_ref)
        )
        return dx, sun_f, ring_f

    @cached_property
    def state_matrix_parts(self) -> ca.Function:
        """``(p) -> (A_0, B)``: the scaled state matrix is ``A_0 + sum_j k_j(phi) B_j``.

        The equations are linear in the state and, at fixed parameters, their state matrix
        ``A = d(dx/dphi)/dx`` is affine in the 2N mesh stiffnesses ``k = (sun..., ring...)``
        [N/m] and depends on the angle through them alone (a transmission error enters the
        forcing only). ``A_0`` (2n, 2n) and ``B`` (2n, 2n * 2N, entry ``[r, 2N c + j]`` the
        slope of ``A[r, c]`` in ``k_j``) are exact coefficients, from the same equations as
        :attr:`rhs` with the stiffnesses as symbols. Used by :mod:`planetias.model.monodromy`.
        """
        s = self.symbols
        n_p = self.balance.sun_deflection.shape[0]
        k = ca.SX.sym("k", 2 * n_p)
        dx, _, _ = self._equations(s["phi"], s["x"], s["p"], list(k[:n_p].nz), list(k[n_p:].nz))
        a = ca.jacobian(dx, s["x"])
        a0 = ca.substitute(a, k, ca.DM.zeros(2 * n_p))
        slopes = ca.horzcat(*[ca.jacobian(a[:, j], k) for j in range(a.shape[1])])
        return ca.Function("state_matrix_parts", [s["p"]], [a0, slopes], ["p"], ["A0", "B"])

    def _sun_transmission_error(self, phi, p, omega_c):
        """The offset sun's transmission error on each sun mesh's line of action [m], [m/s].

        Derivation. Let the sun's geometric centre sit ``e`` off its bearing axis, in the
        direction ``phase`` of the sun's own frame; in the carrier frame that direction is
        ``theta_rel + phase`` with ``theta_rel = (Z_r/Z_s) phi`` the sun's rotation relative
        to the carrier (Eq. 17), so the offset is ``e (cos, sin)(theta_rel + phase)``. The
        sun-planet line of action of planet i touches the sun's base circle at the carrier-frame
        angle ``beta_i = psi_i - alpha_sp`` (``alpha_sp`` the operating pressure angle) and
        runs along the tangent ``d_i = (-sin beta_i, cos beta_i)``: that is the tangent along
        which a positive (driving) sun rotation moves the contact point towards the planet,
        since ``r_c e_r(psi_i) . d_i = r_c sin(alpha_sp) > 0``. A rigid displacement of the
        sun's flank moves the contact by its projection on the line, so the mesh deflection
        (compression positive, as ``r_bs th_s``) gains

        ``delta_i = e (cos, sin)(theta_rel + phase) . d_i = e sin(theta_rel + phase - beta_i)``
        ``        = a sin(x_i) + b cos(x_i)``, ``x_i = theta_rel - psi_i + alpha_sp``,

        with ``(a, b) = e (cos phase, sin phase)``: linear in (a, b), smooth at e = 0. The
        pressure angle shifts every planet's error by the same ``alpha_sp`` (a phase), and
        the radial part of the offset, ``e cos(x_i)`` along the centre line, changes the
        centre distance, not the deflection (it is the stiffness change of the ``geometric``
        model and of Eq. 14). The rate follows at ``theta_rel' = (Z_r/Z_s) Omega_c`` and
        enters the mesh damping with the deflection rate.

        Sources of (a, b): ``eccentricity_offset_a, _b`` [m] in every balance (the torsional
        ones hold the sun's centre on its axis, so the whole projection loads the meshes; in
        the translational-torsional model the sun's bearing lets it orbit), plus, in the
        translational-torsional model with the ``geometric`` eccentricity, its centre offset
        ``eccentricity_a, _b`` [m] (that model's stiffness change and its transmission error).
        """
        a_te, b_te = self.transmission_error_components(p)
        g = self.params.gearset
        return sun_transmission_errors(
            phi,
            a_te,
            b_te,
            omega_c,
            self.balance.sun_line_angles,
            g.ring_teeth / g.sun_teeth,
            (ca.sin, ca.cos),
        )

    def transmission_error_components(self, p):
        """``(a, b)`` [m] of the offset sun's transmission error for parameters ``p`` (numpy
        or casadi): the offset's, plus the geometric centre offset's in the
        translational-torsional model (:meth:`_sun_transmission_error`)."""
        pick = PARAMETER_INDEX
        a_te = p[pick["eccentricity_offset_a"]]
        b_te = p[pick["eccentricity_offset_b"]]
        if (
            self.params.options.dofs == "translational_torsional"
            and self.excitation.eccentricity_model == "geometric"
        ):
            a_te = a_te + p[pick["eccentricity_a"]]
            b_te = b_te + p[pick["eccentricity_b"]]
        return a_te, b_te

    def static_initial_state(self, parameters: np.ndarray | None = None) -> np.ndarray:
        """Scaled state at rest in the static deflection for the load of ``parameters``."""
        torque = (
            self.params.operating.load_torque
            if parameters is None
            else parameters[PARAMETER_INDEX["load_torque"]]
        )
        q = self.static_state(float(torque)).deflection
        return np.concatenate([q / self.q_ref, np.zeros(self.balance.size)])

    # -- conversions -----------------------------------------------------------------------
    def unscale(self, x: np.ndarray, input_speed: float | None = None):
        """Scaled states (2n, m) -> (q [rad|m], dq/dt [rad/s|m/s]) each of shape (n, m)."""
        del input_speed  # the scaling does not depend on the speed
        n = self.balance.size
        x = np.asarray(x, dtype=float)
        q = self.q_ref[:, None] * x[:n]
        return q, self.omega_ref * self.q_ref[:, None] * x[n:]

    def nominal_speeds(self, input_speed: float | None = None) -> np.ndarray:
        """Rigid-body speed of every coordinate in the fixed frame [rad/s] (pins: 0 m/s)."""
        g = self.params.gearset
        speed = self.params.operating.input_speed if input_speed is None else input_speed
        omega_c = speed / self.ratio
        planet = omega_c * (1.0 - g.ring_teeth / g.planet_teeth)
        table = {"sun": speed, "ring": 0.0, "carrier": omega_c, BRAKE: omega_c}
        return np.array(
            [
                0.0 if unit == "m" else table.get(d, planet if d.startswith("planet") else 0.0)
                for d, unit in zip(self.balance.dofs, self.balance.dof_units, strict=True)
            ]
        )

    def energy(self, q: np.ndarray, qdot: np.ndarray, sun_k, ring_k) -> np.ndarray:
        """Kinetic plus potential energy of the vibration [J], for the symmetric balances.

        With the rotating frame's terms (``gyroscopic``) it is the Jacobi integral of the
        carrier frame (the centripetal potential and the centrifugal load's work included),
        which the Coriolis forces leave constant too.

        ``q``, ``qdot`` of shape (n, m); constant mesh stiffnesses ``sun_k``, ``ring_k``.
        """
        if not self.balance.symmetric:
            raise ValueError(
                "the paper's torque balance is not symmetric: it has no energy function"
            )
        k = self.stiffness_matrix(sun_k, ring_k)
        kinetic = 0.5 * np.einsum("im,ij,jm->m", qdot, self.balance.mass, qdot)
        potential = 0.5 * np.einsum("im,ij,jm->m", q, k, q)
        # with the rotating frame's terms this is the Jacobi integral of the carrier frame
        return kinetic + potential - self.centrifugal_force() @ q
