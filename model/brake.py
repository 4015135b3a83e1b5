"""The load as a torque: a brake disc on the carrier shaft's far end.

By default the carrier shaft ties the carrier to the load's shaft end turning at the nominal
output speed (:mod:`planetias.model.torque_balance`): both shaft ends are prescribed speeds,
and the mean torque the carrier shaft delivers in the periodic state is not exactly the load
(the time-varying meshes shift the mean twist; 74.973 of 75 N m on ``paper/sun_fault``). A
brake holds a *torque*, not an angle. With ``ShaftSupports.brake_inertia`` set, the shaft's
far end becomes a body of its own, the brake disc of inertia J_b, on which the load torque
acts; the carrier shaft (k_ct, c_ct of Eqs. 5-6) joins carrier and disc instead of carrier
and ground. Its row is a torque row in every balance:

``J_b th_b'' + c_ct (th_b' - th_c') + k_ct (th_b - th_c) = L T_load``

with ``L`` the carrier's load per unit torque moved from the carrier's row to the disc's
(``L = 1`` for ``paper``, ``-1`` otherwise, in torque units). Averaged over a period of the
periodic state the disc's acceleration and the damper's rate vanish, so the shaft's mean
torque ``L k_ct (th_b - th_c)`` is exactly the load. The disc is one more coordinate,
``brake``, appended after the others; the motor's speed still holds the set (the sun shaft is
the only grounded shaft).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .parameters import PlanetaryModelParameters

__all__ = ["BRAKE", "with_brake"]

BRAKE = "brake"


def _pad_square(matrix: np.ndarray | None) -> np.ndarray | None:
    if matrix is None:
        return None
    n = matrix.shape[0]
    out = np.zeros((n + 1, n + 1))
    out[:n, :n] = matrix
    return out


def _pad_columns(rows: np.ndarray) -> np.ndarray:
    return np.hstack([rows, np.zeros((rows.shape[0], 1))])


def with_brake(balance, params: PlanetaryModelParameters, shaft_damping: float):
    """``balance`` with the brake disc of ``params.shafts.brake_inertia`` on the carrier shaft.

    Parameters
    ----------
    balance : TorqueBalance
        A balance whose carrier shaft is grounded (the speed-held load end).
    params : PlanetaryModelParameters
        Its parameters (the brake's inertia and the carrier shaft's stiffness).
    shaft_damping : float
        c_ct, the carrier shaft's damper [N m s/rad] (Eq. 6), as the balance used it.
    """
    jb = params.shafts.brake_inertia
    k = params.shafts.carrier.stiffness
    if not (math.isfinite(k) and k > 0):
        raise ValueError(
            f"a brake (brake_inertia={jb!r} kg m^2) needs a carrier shaft of finite, positive "
            f"stiffness, not {k!r} N m/rad"
        )
    n = balance.size
    c = balance.index("carrier")
    b = n  # the disc's coordinate, appended
    scale = 1.0 / params.gearset.center_distance if balance.force_rows else 1.0
    mass, stiff, damp = (_pad_square(m) for m in (balance.mass, balance.stiffness, balance.damping))
    mass[b, b] = jb
    stiff[c, b] = -k * scale
    stiff[b, b], stiff[b, c] = k, -k
    damp[c, b] = -shaft_damping * scale
    damp[b, b], damp[b, c] = shaft_damping, -shaft_damping
    load = np.append(balance.load_per_torque, 0.0)
    load[b], load[c] = balance.load_per_torque[c] / scale, 0.0
    shafts = balance.shaft_stiffness
    if shafts is None:
        shafts = np.zeros_like(balance.stiffness)
        s = balance.index("sun")
        shafts[s, s] = balance.stiffness[s, s]
    else:
        shafts = shafts.copy()
        shafts[c, c] = 0.0
    centrifugal = balance.centrifugal_load
    return dataclasses.replace(
        balance,
        dofs=(*balance.dofs, BRAKE),
        dof_units=(*balance.dof_units, "rad"),
        mass=mass,
        stiffness=stiff,
        damping=damp,
        load_per_torque=load,
        sun_deflection=_pad_columns(balance.sun_deflection),
        ring_deflection=_pad_columns(balance.ring_deflection),
        sun_force=_pad_columns(balance.sun_force),
        ring_force=_pad_columns(balance.ring_force),
        shaft_stiffness=_pad_square(shafts),
        gyroscopic=_pad_square(balance.gyroscopic),
        centripetal_stiffness=_pad_square(balance.centripetal_stiffness),
        centrifugal_load=None if centrifugal is None else np.append(centrifugal, 0.0),
    )
