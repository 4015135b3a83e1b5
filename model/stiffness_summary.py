"""What ``planetias stiffness`` reports: each mesh's stiffness curve in numbers (Figs. 2-4,
7, 8), with the fault's and the eccentricity's effect."""

from __future__ import annotations

import numpy as np

from .eccentricity import sun_planet_stiffness_derivative
from .geometry import PlanetaryGearSet
from .mesh_stiffness import _SUMMARY_GRID, MESHES, PairStiffness, pair_stiffness
from .parameters import StiffnessOptions, SunEccentricity, SunToothFault
from .tooth_fault import fault_loss_profile

__all__ = ["stiffness_summary"]


def _curve_summary(pair: PairStiffness, harmonics: int) -> dict:
    grid = (np.arange(_SUMMARY_GRID) + 0.5) / _SUMMARY_GRID
    total = pair.mesh_total(grid)
    series = pair.fourier(harmonics)
    return {
        "min": float(total.min()),
        "max": float(total.max()),
        "mean": float(series.mean),
        "single_pair_min": float(pair.stiffness.min()),
        "single_pair_max": float(pair.stiffness.max()),
        "contact_ratio": float(pair.contact_ratio),
        "approach": float(pair.approach),
        "recess": float(pair.recess),
        "fourier_harmonics": int(harmonics),
        "fourier_fit_error": series.fit_error.as_dict(),
    }


def stiffness_summary(
    gearset: PlanetaryGearSet,
    options: StiffnessOptions | None = None,
    fault: SunToothFault | None = None,
    eccentricity: SunEccentricity | None = None,
) -> dict:
    """JSON-serialisable summary of the mesh stiffnesses [N/m].

    For each mesh: min/max/mean of the total mesh stiffness, the single-pair extremes, the
    contact ratio and its approach/recess split, and the fit error (max and rms relative to
    the peak-to-peak) of a Fourier series with ``options.fourier_harmonics`` harmonics. With a
    fault: its implied stiffness loss, mean loss and the faulty pair's contact ratio. With an
    eccentricity: its (a, b) components and, for the geometric model, the centre distance
    sensitivity of the mean sun-planet stiffness.
    """
    options = StiffnessOptions() if options is None else options
    g = gearset
    out: dict = {"method": options.method, "fillet_foundation": options.fillet_foundation}
    if options.method == "constant":
        for name, value, eps in (
            ("sun_planet", options.constant_sun_planet, g.sun_planet_contact_ratio),
            ("ring_planet", options.constant_ring_planet, g.ring_planet_contact_ratio),
        ):
            out[name] = {"min": value, "max": value, "mean": value, "contact_ratio": eps}
    else:
        for name in MESHES:
            pair = pair_stiffness(g, name, fillet_foundation=options.fillet_foundation)
            out[name] = _curve_summary(pair, options.fourier_harmonics)
    out["fault"] = None
    if fault is not None and options.method != "constant":
        loss, profile = fault_loss_profile(g, fault, fillet_foundation=options.fillet_foundation)
        faulty = pair_stiffness(
            g, "sun_planet", fillet_foundation=options.fillet_foundation, faulty_sun_tooth=fault
        )
        out["fault"] = {
            "kind": fault.kind,
            "tooth": int(fault.tooth),
            "stiffness_loss": float(loss),
            "mean_loss": float(profile.mean_loss),
            "faulty_pair_contact_ratio": float(faulty.contact_ratio),
            "faulty_pair_approach": float(faulty.approach),
        }
    out["eccentricity"] = None
    if eccentricity is not None:
        a, b = eccentricity.components
        entry = {
            "model": eccentricity.model,
            "depth": float(eccentricity.depth),
            "phase": float(eccentricity.phase),
            "a": float(a),
            "b": float(b),
            "eccentricity": float(eccentricity.eccentricity),
        }
        if eccentricity.model == "geometric" and options.method != "constant":
            sensitivity = sun_planet_stiffness_derivative(
                g, fillet_foundation=options.fillet_foundation
            )
            mean = out["sun_planet"]["mean"]
            entry["mean_stiffness_per_center_distance"] = float(sensitivity.series.mean)
            entry["equivalent_depth"] = float(
                eccentricity.eccentricity * abs(sensitivity.series.mean) / mean
            )
        out["eccentricity"] = entry
    return out
