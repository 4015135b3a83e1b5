"""Does a carrier-encoder IAS come from the gear set a scenario describes? Its lines say.

Every excitation of a 2K-H set with a fixed ring repeats with the sun's rotation relative to
the carrier (Table 2), so on the carrier every gear line sits on the comb of harmonics of
``O_s - O_c = Z_r / Z_s`` [cycles/rev] (the mesh at ``Z_r`` included, Eqs. 16-17). A
recording of another gear set puts its lines on another comb. The check finds the sharp
lines of the record's order spectrum (local maxima standing ``line_snr`` times above the
local noise) and weighs the power of those on the scenario's comb against the power of those
off it. The comb includes its aliases about the encoder's sampling order (a carrier IAS
holds mesh harmonics above the Nyquist order: on Table 1's set the strongest line, 1156, is
one). Lines at whole carrier orders that stand no higher than ``line_snr`` times the median
of all whole orders are left out: an encoder's line-spacing error and a carrier runout
repeat every carrier turn and spread over every whole order, whatever the gear set;
a whole-order line far above that, like the mesh harmonics of another ring, still
counts.

A localized fault of a planet or ring tooth adds its own comb (``fault_orders``: harmonics of
``Z_r/Z_p`` and of ``N``, ``planetias orders``'s ``planet_fault`` and ``ring_fault``, with
their aliases from below the sampling order, and from above it where the encoder's line
average carries a harmonic there, ``|sinc(f / PPR)| >= MIN_ALIAS_GAIN``): its lines are the
gear set's too, in the record and in the period scatter (they do not repeat with the sun's
relative revolution). A sharp fault's comb reaches past the sampling order: a realistic ring
tooth's lines near 1.5 PPR fold to just below the Nyquist order. Every fold from above would
put every whole order on a ring's comb when N does not divide the PPR; the gain keeps those
beside a multiple of the PPR out (another sun's line at 14 is not a ring line at 2514). The
fault combs weaken the check where they are dense among the whole orders: for Table 1 the
ring's (N = 3, 2500 = 1 mod 3) and its aliases take two whole orders in three below about
290 orders and all of them above. So with fault combs
the strongest line (above the encoder pattern's level) must sit on the sun's comb: it is a
mesh harmonic in a gear set's IAS, and another ring's mesh harmonics (81 k on a set of 84,
all on the ring's comb of 3) are not on it.

Orders are plain numbers here; this module never imports the model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import median_filter

from ._validation import as_signal, check_positive
from .order_spectrum import order_spectrum

__all__ = ["MIN_ALIAS_GAIN", "GearOrdersCheck", "check_gear_orders"]

MIN_ALIAS_GAIN = 0.1
"""Least gain of the encoder's line average (``|sinc(f / PPR)|`` at true order ``f``) at which
a fault harmonic beyond the sampling order is counted at its alias: 0.21 at 1.5 PPR, where a
realistic ring tooth's comb folds to just below the Nyquist order; 0.006 at PPR + 14, where a
line of another sun is not excused as a fold [-]."""


@dataclass(frozen=True)
class GearOrdersCheck:
    """Where the record's sharp lines sit, against the scenario's comb of gear orders.

    Attributes
    ----------
    family_order : float
        The comb's spacing, ``Z_r / Z_s`` [cycles/rev].
    on_comb_power : float
        Power of the sharp lines on the comb [unit^2].
    off_comb_power : float
        Power of the sharp lines neither on the comb nor at a whole order [unit^2].
    whole_order_power : float
        Power of the sharp lines at whole orders off the comb (encoder line error, runout)
        [unit^2].
    strongest_off_comb : float or None
        Order of the strongest line off the comb and off the whole orders [cycles/rev].
    lines : int
        Sharp lines found [-].
    consistent : bool or None
        True: the lines sit on the scenario's comb; False: most of them do not; None: no
        sharp line, the check cannot tell.
    reason : str
        Plain words.
    """

    family_order: float
    on_comb_power: float
    off_comb_power: float
    whole_order_power: float
    strongest_off_comb: float | None
    lines: int
    consistent: bool | None
    reason: str


def check_gear_orders(
    speed,
    samples_per_rev: float,
    family_order: float,
    *,
    line_snr: float = 10.0,
    max_off_fraction: float = 0.5,
    lines_per_period: int | None = None,
    max_scatter_line_fraction: float = 0.2,
    fault_orders=(),
) -> GearOrdersCheck:
    """Check that the sharp lines of an IAS record sit on the scenario's comb of orders.

    Parameters
    ----------
    speed : array_like (n,)
        IAS on the encoder's equal-angle grid [rad/s] (its mean is removed here).
    samples_per_rev : float
        Samples per carrier revolution (the PPR) [1/rev].
    family_order : float
        ``Z_r / Z_s``, the sun's rotation relative to the carrier [cycles/rev].
    line_snr : float
        A sharp line stands this many times above the local median amplitude [-].
    max_off_fraction : float
        Largest share of the sharp lines' power off the comb (whole orders excluded) of a
        consistent record [-].
    lines_per_period : int, optional
        Samples in the scenario's excitation period, when whole. Then the deviations of the
        record from its average over that period (the period scatter, which a consistent
        stationary record holds only noise in) are searched for sharp lines too: another
        gear set with the same ring (another sun: the mesh comb coincides) leaves its own
        periodic content there.
    max_scatter_line_fraction : float
        Largest share of the scatter's power in sharp lines of a consistent record [-].
    fault_orders : sequence of float
        Orders of the gear set's other localized faults [cycles/rev] (a planet tooth's
        ``Z_r/Z_p``, a ring tooth's ``N``): lines on their harmonics are on the gear set's
        combs, in the record and in its period scatter.

    Returns
    -------
    GearOrdersCheck
    """
    x = as_signal(speed, name="speed")
    if x.ndim != 1:
        raise ValueError(f"speed must be one record (1-D), not of shape {x.shape}")
    if not np.isfinite(x).all():
        raise ValueError(f"speed[{int(np.argmin(np.isfinite(x)))}] is not finite")
    samples_per_rev = check_positive("samples_per_rev", samples_per_rev)
    family_order = check_positive("family_order", family_order)
    line_snr = check_positive("line_snr", line_snr)
    if not 0.0 < max_off_fraction < 1.0:
        raise ValueError(f"{max_off_fraction=} must lie in (0, 1)")
    revolutions = x.size / samples_per_rev
    if revolutions * family_order < 4.0:
        raise ValueError(
            f"{x.size} samples ({revolutions:.3g} revolutions) hold fewer than four periods "
            f"of order {family_order:g}: too short to tell its comb"
        )
    combs = [family_order, *(check_positive("fault_orders", o) for o in fault_orders)]
    on, off, whole_only, strongest, count, leader = _sharp_lines(
        x, samples_per_rev, combs, line_snr
    )

    def verdict(consistent, reason):
        return GearOrdersCheck(
            family_order, on, off, whole_only, strongest, count, consistent, reason
        )

    if lines_per_period is not None and x.size >= 3 * int(lines_per_period):
        period = int(lines_per_period)
        phase = np.arange(x.size) % period
        mean = np.bincount(phase, weights=x, minlength=period) / np.bincount(phase)
        scatter = x - mean[phase]
        total = float(
            np.sum(order_spectrum(scatter, samples_per_rev, window="hann").amplitude ** 2)
        )
        # what repeats with the period stays out of the scatter: its lines on the sun's comb
        # are residue, those on another fault's comb are that fault's, the rest another's
        s_on = _sharp_lines(scatter, samples_per_rev, combs[:1], line_snr)[0]
        s_off = _sharp_lines(scatter, samples_per_rev, combs, line_snr)[1]
        periodic = s_on + s_off
        if total > 0 and periodic / total > max_scatter_line_fraction:
            return verdict(
                False,
                f"{100 * periodic / total:.3g} % of what does not repeat with the scenario's "
                f"excitation period ({period} samples) sits in sharp lines: the recording holds "
                "periodic content of another period, so it is not of this gear set (check the "
                "tooth counts) or not stationary",
            )
    if count == 0 or on + off == 0.0:
        return verdict(
            None, "no sharp line stands out of the noise: the gear set cannot be checked"
        )
    share = off / (on + off)
    if len(combs) > 1 and leader is not None and not leader[1]:
        return verdict(
            False,
            f"the strongest line, at order {leader[0]:.6g}, is off the harmonics of order "
            f"{family_order:.6g} (Z_r/Z_s of the scenario), where a gear set's mesh lines "
            "are; a tooth fault's comb of this gear set would lie beside them, weaker: the "
            "recording is not of this gear set (check the tooth counts)",
        )
    if share <= max_off_fraction:
        return verdict(
            True,
            f"{100 * (1 - share):.3g} % of the sharp lines' power (whole carrier orders "
            f"aside) lies on the harmonics of order {family_order:.6g} (Z_r/Z_s)"
            + "".join(f" or {o:.6g}" for o in combs[1:])
            + (" (fault orders)" if len(combs) > 1 else ""),
        )
    return verdict(
        False,
        f"{100 * share:.3g} % of the sharp lines' power lies off the harmonics of order "
        f"{family_order:.6g} (Z_r/Z_s of the scenario) and off the whole carrier orders, "
        f"the strongest at order {strongest:.6g}: the recording is not of this gear set "
        "(check the tooth counts)",
    )


def _carried(cycles_per_line):
    """Where the IAS of one line, the speed averaged over its angle, keeps at least
    :data:`MIN_ALIAS_GAIN` of a harmonic of ``cycles_per_line`` cycles a line: the average's
    gain is ``|sinc(cycles_per_line)|``, nought at every whole multiple of the PPR."""
    return np.abs(np.sinc(cycles_per_line)) >= MIN_ALIAS_GAIN


def _sharp_lines(x, samples_per_rev, combs, line_snr):
    """Power of the sharp lines on and off the combs (harmonics of any of ``combs``), at
    pattern-level whole orders, and the strongest off the combs, and how many sharp lines
    there are."""
    spectrum = order_spectrum(x - x.mean(), samples_per_rev, window="hann")
    orders, amplitude = spectrum.orders, spectrum.amplitude
    resolution = spectrum.resolution
    local = median_filter(amplitude, size=101, mode="nearest")
    peak = np.zeros(amplitude.size, dtype=bool)
    peak[1:-1] = (amplitude[1:-1] >= amplitude[:-2]) & (amplitude[1:-1] > amplitude[2:])
    sharp = peak & (amplitude > line_snr * np.maximum(local, 1e-300)) & (orders > 0.5 * resolution)
    # a Hann-windowed line peaks at the bin nearest to its order: within half a bin
    tolerance = 0.6 * resolution
    on_comb = np.zeros(orders.size, dtype=bool)
    for k, family_order in enumerate(combs):
        # the sun's comb with its aliases from both sides of the sampling order; a fault's
        # harmonics, their aliases from below it, and from above it only where the line
        # average carries them (module notes)
        above = samples_per_rev + orders
        folds = [
            (orders, True),
            (samples_per_rev - orders, True),
            (above, True if k == 0 else _carried(above / samples_per_rev)),
        ]
        for folded, carried in folds:
            harmonic = folded / family_order
            on_comb |= carried & (np.abs(harmonic - np.rint(harmonic)) * family_order <= tolerance)
        if k == 0:
            on_sun = on_comb.copy()  # the sun's comb alone (combs[0] is always the sun's)
    whole = np.abs(orders - np.rint(orders)) <= tolerance
    integers = np.arange(1, int(orders[-1]) + 1)
    if integers.size:
        pattern = float(np.median(amplitude[spectrum.bin_of(integers)]))
        whole &= amplitude <= line_snr * pattern  # the encoder pattern's level, not above
    power = amplitude**2
    on = float(power[sharp & on_comb].sum())
    off_mask = sharp & ~on_comb & ~whole
    off = float(power[off_mask].sum())
    whole_only = float(power[sharp & ~on_comb & whole].sum())
    strongest = None
    if off_mask.any():
        strongest = float(orders[off_mask][np.argmax(amplitude[off_mask])])
    count = int(sharp.sum())
    # the strongest line above the pattern's level: a gear set's mesh harmonic, on the
    # sun's comb; a fault's sidebands beside it are weaker
    counted = sharp & ~(whole & ~on_comb)
    leader = None
    if counted.any():
        i = int(np.flatnonzero(counted)[np.argmax(amplitude[counted])])
        leader = (float(orders[i]), bool(on_sun[i]))
    return on, off, whole_only, strongest, count, leader
