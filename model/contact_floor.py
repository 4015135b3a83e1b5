"""A mesh cannot pull: the floor under a faulty mesh's smoothed stiffness.

In the exact geometry a faulty pair keeps ``k_pair (1 - s w) >= 0`` of its stiffness, so a mesh
is never softer than zero: at ``s = 1`` a tooth alone in contact carries nothing, and its mesh
goes slack until the next pair engages. The model's mesh stiffness is smooth instead
(:mod:`.excitation`): the healthy mesh a Fourier series over one mesh cycle, each faulty
pair's drop a series over its gear's revolution, truncated at other harmonics. Where the two
overlap on the single-contact part of the engagement, the drop's series overshoots the mesh's
by a few per cent of the pair's stiffness: on Table 1's set the sun-planet mesh reaches zero
at a sun-tooth loss of 0.941 and -3.6e7 N/m (4 % of its mean) at 1, the ring-planet mesh zero
at 0.921 (measured over a carrier turn). A negative stiffness is no gear: the prediction loses
its periodic orbit (NaN from a loss of 0.945) and a severe fault cannot be fitted.

The floor keeps the stiffness where it is above ``k0`` (:data:`FLOOR_FRACTION` of the mesh's
mean) and, below, bends it smoothly towards zero,

    ``k0 exp(t - t^2/2)``, ``t = k/k0 - 1 <= 0``,

which meets ``k`` with the same value, slope and curvature at ``k = k0`` (C2, so an adaptive
integrator does not see a corner), rises monotonically with ``k`` and is positive: a mesh
that the smoothing would make pull is slack instead (``6e-6 k0`` at ``k = -3 k0``). Above
``k0`` the stiffness is untouched to the bit; the losses at which any mesh of Table 1 reaches
``k0`` are above 0.9.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["FLOOR_FRACTION", "casadi_floor", "floor_and_slope"]

#: Where the floor starts, as a fraction of the mesh's mean healthy stiffness [-].
FLOOR_FRACTION = 0.01


def _bent(k, k0, exp):
    t = k / k0 - 1.0
    return k0 * exp(t - 0.5 * t * t)


def casadi_floor(k, k0: float):
    """The floored mesh stiffness [N/m] of a casadi expression ``k`` [N/m]; ``k0`` [N/m] > 0."""
    if not k0 > 0.0:
        raise ValueError(f"k0={k0!r} must be a positive stiffness [N/m]")
    return ca.if_else(k >= k0, k, _bent(ca.fmin(k, k0), k0, ca.exp))


def floor_and_slope(k: np.ndarray, k0: float) -> tuple[np.ndarray, np.ndarray]:
    """The floored stiffness [N/m] and its derivative with respect to ``k`` [-] (numpy).

    The derivative chains the floor into every derivative of the stiffness (loss, carrier
    angle): ``(1 - t) exp(t - t^2/2)`` below ``k0``, 1 above.
    """
    if not k0 > 0.0:
        raise ValueError(f"k0={k0!r} must be a positive stiffness [N/m]")
    k = np.asarray(k, dtype=float)
    below = k < k0
    if not below.any():
        return k, np.ones_like(k)
    t = np.minimum(k, k0) / k0 - 1.0
    bent = k0 * np.exp(t - 0.5 * t * t)
    return np.where(below, bent, k), np.where(below, (1.0 - t) * bent / k0, 1.0)
