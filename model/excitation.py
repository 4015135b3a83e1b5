"""Time-varying mesh stiffness of every mesh as a smooth function of the carrier angle.

This is where the stiffness room's single-pair curves become the model's excitation
(Section 3, Eqs. 13-14). Every mesh stiffness is a function of the nominal carrier angle
``phi`` [rad] and of four symbolic parameters, so that estimation reuses exactly the
simulated equations:

* ``stiffness_loss`` s: the faulty sun tooth's pair loses ``s * w(u)`` of its stiffness;
* ``eccentricity_a``, ``eccentricity_b``: (a, b) = depth (cos phase, sin phase) of Eq. 14;
* ``fault_tooth``: the faulty tooth's index, a real number (integers are physical teeth);
* ``planet_fault_loss``, ``planet_fault_tooth``, ``planet_fault_planet``: a faulty planet
  tooth, felt by that planet's sun mesh and ring mesh, each on its own flank with its own
  pair curve; the planet index weighs planet i by ``max(0, 1 - |planet - i|)`` (one at its
  integer, zero at the others: used at integers only);
* ``ring_fault_loss``, ``ring_fault_tooth``: a faulty ring tooth, felt by every planet's ring
  mesh once a carrier revolution.

Where each faulty tooth meets its meshes: :mod:`planetias.model.fault_timing` (the
derivation). With all three losses zero the stiffness is that of the healthy meshes and
Eq. 14's eccentricity, exactly (``x - 0 * y`` is ``x``).

Which faults the expressions hold is chosen (``locations``): the sun's always, a planet's and
the ring's when asked for (:func:`build_excitation`: when the condition has them). Their
B-spline calls in the ring meshes' stiffness are what keeps a healthy or sun-fault model
from being exactly what it was: casadi's Jacobian keeps a zero-seeded forward call of every
spline among the stiffness's terms, which changes the rounding of the state matrix CVODES
iterates with by an ulp (2.7e-6 rad/s of carrier IAS over a turn of ``paper/healthy``,
measured), where the right-hand side itself is the same to the bit. A model without them is
the model as it was, to the bit; a nonzero loss of a fault it does not hold is refused.

The same expressions in numpy at a set of nodes, with their derivatives, are the mixin
:class:`~.node_stiffness.NodeStiffness` (what the identification's discretisation evaluates).

A mesh cannot pull: each mesh's stiffness, faults included, is floored smoothly at 1 % of its
mean before Eq. 14's modulation (:mod:`.contact_floor`); above that nothing changes to the bit.

Smoothness (an adaptive integrator needs a smooth right-hand side): the healthy mesh stiffness
is a Fourier series in the mesh angle, as in the paper (Section 3.1); each faulty pair's
stiffness drop is the same truncated Fourier series over one revolution of its tooth relative
to the carrier (Z_s, Z_p or Z_r mesh cycles), tabulated and interpolated by a cubic B-spline
so that its cost does not grow with the number of harmonics (:mod:`.fault_pulses`). Nothing
inside the integrator branches.
"""

from __future__ import annotations

import copy
import math

import casadi as ca
import numpy as np

from .contact_floor import FLOOR_FRACTION, casadi_floor, floor_and_slope
from .eccentricity import center_distance_changes, modulation_factor
from .fault_pulses import LSTSQ_HARMONICS, fault_pulse, wrap_centred
from .fault_timing import planet_tooth_ring_offsets, ring_tooth_offsets
from .faults import FAULT_LOCATIONS
from .fourier import FourierSeries
from .geometry import PlanetaryGearSet
from .mesh_values import ConstantPair, MeshStiffnessValues, PairCurve
from .node_memo import NodeMemo
from .node_stiffness import FAULT_PARAMETERS, NodeStiffness, planet_weight
from .parameter_vector import PARAMETER_INDEX
from .parameters import Condition, StiffnessOptions, SunEccentricity, SunToothFault

__all__ = [
    "FAULT_PARAMETERS",
    "ConstantPair",
    "MeshExcitation",
    "MeshStiffnessValues",
    "PairCurve",
    "build_excitation",
]


def _mesh_series(pair, harmonics: int) -> FourierSeries:
    """Fourier series of a mesh's total stiffness over one mesh cycle (period 1)."""
    if hasattr(pair, "fourier"):
        return pair.fourier(harmonics)  # exact coefficients, jumps where they are
    grid = np.arange(8 * harmonics + 8) / (8 * harmonics + 8)
    return FourierSeries.fit(grid, pair.mesh_total(grid), 1.0, harmonics)


class MeshExcitation(NodeStiffness):
    """Mesh stiffness of the N sun-planet and N ring-planet meshes versus carrier angle.

    Parameters
    ----------
    gearset : PlanetaryGearSet
        Geometry, phases and tooth counts.
    sun_pair, ring_pair : PairCurve
        Single-pair stiffness curves of the sun-planet and ring-planet meshes.
    options : StiffnessOptions
        Harmonics kept (``fourier_harmonics`` of the mesh order; ``fault_harmonics`` of the
        relative sun rotation, and as many per mesh cycle for a planet's and the ring's
        tooth: ``ceil(fault_harmonics Z/Z_s)`` over their Z cycles).
    fault_profile : callable or None
        ``w(u)`` in [0, 1], the shape of the faulty sun pair's stiffness loss along its
        engagement (u in mesh cycles from the pitch point). ``None``: uniform, ``w = 1``.
    eccentricity_model : {'modulation', 'geometric'}
        Eq. 14 modulation, or ``k + delta_a dk/da`` with ``sun_pair_derivative``.
    sun_pair_derivative : FourierSeries or None
        ``dk_mesh/da(u)`` [N/m^2] of the sun-planet mesh for the geometric model.
    planet_profiles : dict or None
        ``{'sun_planet': w, 'ring_planet': w}`` of a faulty planet tooth on its two meshes
        (:func:`.tooth_fault.tooth_fault_profiles`); ``None`` (or a mesh left out): uniform.
    ring_profile : callable or None
        ``w(u)`` of a faulty ring tooth; ``None``: uniform.
    locations : sequence of {'sun', 'planet', 'ring'}
        The faults the expressions hold (the sun's always; module notes).

    Conventions: the modulation model is Eq. 14, ``1 + a sin(x) + b cos(x)`` with
    ``x = theta_rel - psi_i``; the geometric model changes each centre distance by
    ``-(a cos x - b sin x)`` [m] (``(a, b) = e (cos phase, sin phase)``, the phase being the
    direction of the sun's offset), see :mod:`planetias.model.eccentricity`. Eq. 14's
    modulation acts on the whole sun-planet stiffness, a faulty planet tooth's pair included.
    """

    def __init__(
        self,
        gearset: PlanetaryGearSet,
        sun_pair: PairCurve,
        ring_pair: PairCurve,
        options: StiffnessOptions,
        fault_profile=None,
        eccentricity_model: str = "modulation",
        sun_pair_derivative=None,
        planet_profiles=None,
        ring_profile=None,
        locations=("sun",),
    ):
        unknown = set(locations) - set(FAULT_LOCATIONS)
        if unknown:
            raise ValueError(
                f"locations={tuple(locations)!r}: {sorted(unknown)} not in {FAULT_LOCATIONS}"
            )
        self.locations = tuple(w for w in FAULT_LOCATIONS if w == "sun" or w in locations)
        if eccentricity_model not in {"modulation", "geometric"}:
            raise ValueError(f"{eccentricity_model=} is not 'modulation' or 'geometric'")
        if eccentricity_model == "geometric" and sun_pair_derivative is None:
            raise ValueError("the geometric eccentricity model needs sun_pair_derivative")
        self.gearset = gearset
        self.options = options
        self.eccentricity_model = eccentricity_model
        self.sun_pair = sun_pair
        self.ring_pair = ring_pair
        h = options.fourier_harmonics
        self.sun_series = _mesh_series(sun_pair, h)
        self.ring_series = _mesh_series(ring_pair, h)
        # a mesh cannot pull (:mod:`.contact_floor`)
        self.sun_floor = FLOOR_FRACTION * self.sun_series.mean
        self.ring_floor = FLOOR_FRACTION * self.ring_series.mean
        self.sun_derivative_series = (
            None if sun_pair_derivative is None else sun_pair_derivative.truncated(h)
        )
        g, per_sun = gearset, options.fault_harmonics
        # the sun's pulse as it always was up to the default harmonics (least squares over one
        # relative sun revolution, to the bit); the FFT's same coefficients beyond
        method = "lstsq" if per_sun <= LSTSQ_HARMONICS else "fft"
        self.sun_pulse = fault_pulse(
            "fault_drop", sun_pair, fault_profile, g.sun_teeth, per_sun, method=method
        )
        self.fault_series = self.sun_pulse.series
        planet_profiles = planet_profiles or {}
        planet_h = -(-per_sun * g.planet_teeth // g.sun_teeth)
        self.planet_pulses = {}
        if "planet" in self.locations:
            self.planet_pulses = {
                mesh: fault_pulse(
                    f"planet_{mesh}_drop", pair, planet_profiles.get(mesh), g.planet_teeth, planet_h
                )
                for mesh, pair in (("sun_planet", sun_pair), ("ring_planet", ring_pair))
            }
        ring_h = -(-per_sun * g.ring_teeth // g.sun_teeth)
        self.ring_pulse = None
        if "ring" in self.locations:
            self.ring_pulse = fault_pulse(
                "ring_drop", ring_pair, ring_profile, g.ring_teeth, ring_h
            )
        self._planet_ring_offsets = planet_tooth_ring_offsets(g)
        self._ring_offsets = ring_tooth_offsets(g)
        self._node_memo = NodeMemo()

    def on_gearset(self, gearset):
        """This excitation on ``gearset``, the same teeth and planets at other positions:
        the series and pulses shared, what the planets' positions place recomputed, an
        empty memo (:mod:`.planet_positions`)."""
        same = ("planets", "sun_teeth", "planet_teeth", "ring_teeth")
        if any(getattr(self.gearset, n) != getattr(gearset, n) for n in same):
            raise ValueError("on_gearset moves the planets only: the teeth and planets must stay")
        other = copy.copy(self)
        other.gearset = gearset
        other._planet_ring_offsets = planet_tooth_ring_offsets(gearset)
        other._ring_offsets = ring_tooth_offsets(gearset)
        other._node_memo = NodeMemo(self._node_memo.limit_bytes)
        return other

    def fault_drop(self, v):
        """Smoothed stiffness drop of the faulty sun pair at s = 1 [N/m] (numpy, the exact
        truncated series; the model interpolates it with a cubic B-spline).

        ``v`` is the sun-planet mesh position relative to the faulty tooth's pitch point,
        wrapped to [-Z_s/2, Z_s/2) [mesh cycles].
        """
        return self.fault_series(v)

    # -- positions -------------------------------------------------------------------------
    def _faulty_offsets(self) -> np.ndarray:
        """Mesh position of tooth 0 at each planet's pitch point, mod Z_s [mesh cycles]."""
        return np.array(
            [self.gearset.faulty_tooth_pitch_position(0, i) for i in range(self.gearset.planets)]
        )

    def _sun_relative_angle(self, phi):
        g = self.gearset
        return g.ring_teeth / g.sun_teeth * phi

    def _planet_positions(self, i, u_s, u_r, planet_tooth, ring_tooth, floor=np.floor):
        """``v`` of the faulty planet tooth on planet i's sun and ring mesh, and of the faulty
        ring tooth on its ring mesh [mesh cycles] (:mod:`.fault_timing`; numpy or casadi)."""
        g = self.gearset
        zp, zr = g.planet_teeth, g.ring_teeth
        v_ps = wrap_centred(u_s - planet_tooth + zp / 2, zp, floor)
        v_pr = wrap_centred(u_r - planet_tooth - self._planet_ring_offsets[i] + zp / 2, zp, floor)
        v_r = wrap_centred(u_r - ring_tooth - self._ring_offsets[i] + zr / 2, zr, floor)
        return v_ps, v_pr, v_r

    def _check_losses(self, planet_loss, ring_loss) -> tuple[bool, bool]:
        """Whether the planet's and the ring's terms are evaluated; a loss of a fault these
        expressions do not hold is refused (module notes)."""
        for where, loss in (("planet", planet_loss), ("ring", ring_loss)):
            if loss != 0.0 and where not in self.locations:
                raise ValueError(
                    f"{where}_fault_loss={loss!r} but this excitation holds the faults "
                    f"{self.locations} only: build the model with fault_locations including "
                    f"{where!r}"
                )
        return "planet" in self.locations, "ring" in self.locations

    # -- numpy evaluation (figures, checks) ---------------------------------------------------
    def stiffness(
        self,
        phi,
        stiffness_loss=0.0,
        eccentricity=(0.0, 0.0),
        fault_tooth=0.0,
        *,
        planet_fault=(0.0, 0.0, 0.0),
        ring_fault=(0.0, 0.0),
    ):
        """Mesh stiffnesses at carrier angles ``phi`` [rad] (numpy, the exact series).

        ``planet_fault`` is ``(loss, tooth, planet)`` and ``ring_fault`` ``(loss, tooth)``.

        Returns
        -------
        sun_planet, ring_planet : ndarray, shape (N, len(phi))
            Stiffness of each planet's sun and ring mesh [N/m].
        """
        g = self.gearset
        phi = np.atleast_1d(np.asarray(phi, dtype=float))
        mesh = g.ring_teeth * phi / (2.0 * np.pi)
        sun = np.empty((g.planets, phi.size))
        ring = np.empty_like(sun)
        offsets = self._faulty_offsets()
        rel = self._sun_relative_angle(phi)
        a, b = eccentricity
        p_loss, p_tooth, p_index = planet_fault
        r_loss, r_tooth = ring_fault
        with_planet, with_ring = self._check_losses(p_loss, r_loss)
        zs = g.sun_teeth
        for i in range(g.planets):
            u = mesh + g.sun_planet_phases[i]
            ur = mesh + g.ring_planet_phases[i]
            v = np.mod(u + fault_tooth - offsets[i] + zs / 2, zs) - zs / 2
            v_ps, v_pr, v_r = self._planet_positions(i, u, ur, p_tooth, r_tooth)
            weight = p_loss * planet_weight(p_index, i, np.maximum, np.abs)
            k = self.sun_series(u) - stiffness_loss * self.fault_drop(v)
            kr = self.ring_series(ur)
            if with_planet:
                k = k - weight * self.planet_pulses["sun_planet"](v_ps)
                kr = kr - weight * self.planet_pulses["ring_planet"](v_pr)
            if with_ring:
                kr = kr - r_loss * self.ring_pulse(v_r)
            k, kr = floor_and_slope(k, self.sun_floor)[0], floor_and_slope(kr, self.ring_floor)[0]
            psi = g.planet_angles[i]
            if self.eccentricity_model == "modulation":
                k = k * modulation_factor(rel, psi, a, b)
            else:
                k = k + center_distance_changes(rel, psi, a, b) * self.sun_derivative_series(u)
            sun[i], ring[i] = k, kr
        return sun, ring

    # -- casadi expressions (the model) -----------------------------------------------------
    def casadi_stiffness(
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
    ):
        """Symbolic mesh stiffnesses [N/m] for casadi symbols (SX or MX).

        Returns two lists of N expressions (sun-planet, ring-planet). The eccentricity
        components are in [-] for the modulation model and in [m] for the geometric one.
        The planet's and ring's parameters act only where :attr:`locations` holds them.
        """
        g = self.gearset
        zs = g.sun_teeth
        mesh_angle = g.ring_teeth * phi
        cos_m, sin_m = ca.cos(mesh_angle), ca.sin(mesh_angle)
        rel = self._sun_relative_angle(phi)
        offsets = self._faulty_offsets()
        mesh_cycles = g.ring_teeth * phi / (2.0 * np.pi)
        with_planet, with_ring = "planet" in self.locations, "ring" in self.locations
        sun, ring = [], []
        for i in range(g.planets):
            gs = 2.0 * np.pi * g.sun_planet_phases[i]
            c1 = cos_m * math.cos(gs) - sin_m * math.sin(gs)
            s1 = sin_m * math.cos(gs) + cos_m * math.sin(gs)
            k = self.sun_series.casadi_from(c1, s1)
            u = mesh_cycles + g.sun_planet_phases[i]
            ur = mesh_cycles + g.ring_planet_phases[i]
            v = wrap_centred(u + fault_tooth - offsets[i] + zs / 2, zs, ca.floor)
            k = k - stiffness_loss * self.sun_pulse.spline(v)
            v_ps, v_pr, v_r = self._planet_positions(i, u, ur, planet_tooth, ring_tooth, ca.floor)
            weight = planet_loss * planet_weight(planet_index, i, ca.fmax, ca.fabs)
            if with_planet:
                k = k - weight * self.planet_pulses["sun_planet"].spline(v_ps)
            k = casadi_floor(k, self.sun_floor)
            psi = g.planet_angles[i]
            if self.eccentricity_model == "modulation":
                k = k * modulation_factor(rel, psi, ecc_a, ecc_b)
            else:
                dk = self.sun_derivative_series.casadi_from(c1, s1)
                k = k + center_distance_changes(rel, psi, ecc_a, ecc_b) * dk
            sun.append(k)
            gr = 2.0 * np.pi * g.ring_planet_phases[i]
            c1r = cos_m * math.cos(gr) - sin_m * math.sin(gr)
            s1r = sin_m * math.cos(gr) + cos_m * math.sin(gr)
            kr = self.ring_series.casadi_from(c1r, s1r)
            if with_planet:
                kr = kr - weight * self.planet_pulses["ring_planet"].spline(v_pr)
            if with_ring:
                kr = kr - ring_loss * self.ring_pulse.spline(v_r)
            ring.append(casadi_floor(kr, self.ring_floor))
        return sun, ring

    def casadi_stiffness_of(self, phi, p):
        """:meth:`casadi_stiffness` with its parameters taken from the vector ``p`` by name."""
        names = ("stiffness_loss", "eccentricity_a", "eccentricity_b", "fault_tooth")
        return self.casadi_stiffness(
            phi, *(p[PARAMETER_INDEX[n]] for n in (*names, *FAULT_PARAMETERS))
        )

    @property
    def mean_sun_planet(self) -> float:
        """Mean healthy sun-planet mesh stiffness [N/m]."""
        return self.sun_series.mean

    @property
    def mean_ring_planet(self) -> float:
        """Mean ring-planet mesh stiffness [N/m]."""
        return self.ring_series.mean

    def fit_error(self) -> dict[str, float]:
        """Largest error of the Fourier fits relative to the peak-to-peak stiffness [-]."""
        grid = np.linspace(0.0, 1.0, 2001, endpoint=False) + 0.5 / 2001
        out = {}
        for name, pair, series in (
            ("sun_planet", self.sun_pair, self.sun_series),
            ("ring_planet", self.ring_pair, self.ring_series),
        ):
            exact = pair.mesh_total(grid)
            span = float(np.ptp(exact)) or float(np.max(np.abs(exact)))
            out[name] = float(np.max(np.abs(series(grid) - exact)) / span)
        return out


def build_excitation(
    gearset: PlanetaryGearSet,
    options: StiffnessOptions,
    fault: SunToothFault | None = None,
    eccentricity: SunEccentricity | None = None,
    condition: Condition | None = None,
    locations=None,
) -> MeshExcitation:
    """Excitation for a gear set from the stiffness options (potential energy or constant).

    ``condition`` gives every fault's shape (the sun's ``fault`` and ``eccentricity`` are
    taken from it when given); ``locations`` the faults the expressions hold, by default the
    sun's and those the condition gives (:class:`MeshExcitation`).
    """
    from .tooth_fault import condition_fault_shapes as _shapes

    if condition is None:
        condition = Condition(sun_fault=fault, sun_eccentricity=eccentricity)
    if locations is None:
        locations = ("sun", *condition.faults)
    eccentricity = condition.sun_eccentricity
    if options.method == "constant":
        sun_pair = ConstantPair(options.constant_sun_planet, gearset.sun_planet_contact_ratio)
        ring_pair = ConstantPair(options.constant_ring_planet, gearset.ring_planet_contact_ratio)
        derivative = None
    else:
        from . import mesh_stiffness

        sun_pair = mesh_stiffness.pair_stiffness(
            gearset, "sun_planet", fillet_foundation=options.fillet_foundation
        )
        ring_pair = mesh_stiffness.pair_stiffness(
            gearset, "ring_planet", fillet_foundation=options.fillet_foundation
        )
        derivative = None
        if eccentricity is not None and eccentricity.model == "geometric":
            from . import eccentricity as ecc_module

            derivative = ecc_module.sun_planet_stiffness_derivative(
                gearset, fillet_foundation=options.fillet_foundation
            ).series
    # the stiffness route: Eq. 14's modulation unless the centre distance is recomputed (the
    # transmission error of the other models is in the equations, not in the stiffness)
    geometric = eccentricity is not None and eccentricity.model == "geometric"
    model = "geometric" if geometric else "modulation"
    return MeshExcitation(
        gearset,
        sun_pair,
        ring_pair,
        options,
        eccentricity_model=model,
        sun_pair_derivative=derivative,
        locations=locations,
        **_shapes(gearset, options, condition),
    )
