"""Mesh-stiffness figures in the manner of the paper's Figs. 2, 3, 4, 7 and 8.

Each ``figure_*`` function takes numpy curves and returns a
:class:`matplotlib.figure.Figure` (the single-panel ones draw into a given ``ax`` instead);
:func:`stiffness_figures` computes the curves of a gear set from the model room and returns
all five by file name. Nothing here saves a file or selects a backend: write them with
:func:`planetias.scenarios.reports.figure_io.save_figure`. matplotlib is imported only when drawing.
"""

from __future__ import annotations

import math

import numpy as np

from .figure_io import new_figure

__all__ = [
    "figure_2_sun_planet",
    "figure_3_ring_planet",
    "figure_4_fault",
    "figure_7_eccentric_sun",
    "figure_8_eccentric_faulty_sun",
    "stiffness_figures",
]

_DPI = 150


def _check(angle, *curves) -> np.ndarray:
    angle = np.asarray(angle, dtype=float)
    if angle.ndim != 1 or angle.size < 2:
        raise ValueError(f"angle must be a 1-D array of >= 2 samples, got shape {angle.shape}")
    for curve in curves:
        if np.shape(curve)[-1] != angle.size:
            raise ValueError(
                f"a curve of shape {np.shape(curve)} does not match {angle.size} angles"
            )
    return angle


def _single(angle, stiffness, title, xlabel, ax=None):
    angle = _check(angle, stiffness)
    fig, ax = _figure_and_axes(ax)
    ax.plot(angle, np.asarray(stiffness) / 1e8, color="tab:blue", lw=1.2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("mesh stiffness [$10^8$ N/m]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    return fig


def _figure_and_axes(ax):
    """``(figure, axes)``: a new 7 x 3.2 in figure, or the figure of the given axes."""
    if ax is not None:
        return ax.get_figure(), ax
    fig = new_figure(7.0, 3.2, dpi=_DPI)
    return fig, fig.subplots()


def figure_2_sun_planet(angle, stiffness, *, xlabel="carrier angle [rad]", ax=None):
    """Fig. 2: mesh stiffness of one sun-planet mesh against the angle [N/m].

    Returns the :class:`matplotlib.figure.Figure` (that of ``ax`` when given).
    """
    return _single(angle, stiffness, "Mesh stiffness of one sun-planet pair", xlabel, ax)


def figure_3_ring_planet(angle, stiffness, *, xlabel="carrier angle [rad]", ax=None):
    """Fig. 3: mesh stiffness of one ring-planet mesh against the angle [N/m].

    Returns the :class:`matplotlib.figure.Figure` (that of ``ax`` when given).
    """
    return _single(angle, stiffness, "Mesh stiffness of one planet-ring pair", xlabel, ax)


def figure_4_fault(angle, healthy, faulty, *, xlabel="carrier angle [rad]", ax=None):
    """Fig. 4: healthy (solid) and faulty-sun (red dashed) sun-planet mesh stiffness [N/m].

    Returns the :class:`matplotlib.figure.Figure` (that of ``ax`` when given).
    """
    angle = _check(angle, healthy, faulty)
    fig, ax = _figure_and_axes(ax)
    ax.plot(angle, np.asarray(healthy) / 1e8, color="tab:blue", lw=1.2, label="healthy")
    ax.plot(angle, np.asarray(faulty) / 1e8, "r--", lw=1.2, label="sun tooth fault")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("mesh stiffness [$10^8$ N/m]")
    ax.set_title("Healthy and faulty sun: one sun-planet mesh")
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    return fig


def _per_planet(angle, stiffness, reference, title, xlabel):
    """One panel per planet; one legend above them all, so that none covers a trace."""
    stiffness = np.atleast_2d(np.asarray(stiffness, dtype=float))
    angle = _check(angle, stiffness)
    n = stiffness.shape[0]
    fig = new_figure(7.0, 2.2 * n + 0.6, dpi=_DPI)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for i, ax in enumerate(axes):
        if reference is not None:
            ax.plot(angle, np.asarray(reference)[i] / 1e8, color="0.6", lw=0.8, label="healthy")
        ax.plot(angle, stiffness[i] / 1e8, color="tab:red", lw=1.0, label="this condition")
        ax.set_ylabel("$10^8$ N/m")
        ax.set_title(f"planet #{i + 1}", loc="left", fontsize=9)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=2)
    axes[-1].set_xlabel(xlabel)
    return fig


def figure_7_eccentric_sun(angle, stiffness, *, healthy=None, xlabel="carrier angle [rad]"):
    """Fig. 7: eccentric sun, sun-planet stiffness of planets #1..#N, shape (N, M) [N/m].

    Returns a :class:`matplotlib.figure.Figure`, one panel per planet.
    """
    return _per_planet(
        angle, stiffness, healthy, "Eccentric sun: sun-planet mesh stiffness", xlabel
    )


def figure_8_eccentric_faulty_sun(angle, stiffness, *, healthy=None, xlabel="carrier angle [rad]"):
    """Fig. 8: eccentric faulty sun, sun-planet stiffness of planets #1..#N [N/m].

    Returns a :class:`matplotlib.figure.Figure`, one panel per planet.
    """
    return _per_planet(
        angle, stiffness, healthy, "Eccentric faulty sun: sun-planet mesh stiffness", xlabel
    )


def stiffness_figures(
    gearset, options=None, fault=None, eccentricity=None, *, samples=4000
) -> dict:
    """Compute the stiffness curves of ``gearset`` and draw Figs. 2, 3, 4, 7 and 8.

    Figs. 2-3 span five mesh cycles of planet #1; Figs. 4, 7 and 8 one relative sun
    revolution (``2 pi Z_s / Z_r`` of carrier angle), over which every sun-fixed excitation
    repeats. Without a ``fault`` a 30 % uniform loss illustrates Fig. 4; without an
    ``eccentricity`` a 5 % modulation illustrates Figs. 7-8.

    Returns
    -------
    dict of str -> matplotlib.figure.Figure
        The figures by file name (``fig2_sun_planet_stiffness.png``, ...), in figure order.
    """
    from planetias.model.eccentricity import eccentric_sun_planet_stiffness
    from planetias.model.mesh_stiffness import mesh_stiffness_per_planet
    from planetias.model.parameters import StiffnessOptions, SunEccentricity, SunToothFault

    options = StiffnessOptions() if options is None else options
    fault = SunToothFault(kind="uniform", stiffness_loss=0.3) if fault is None else fault
    eccentricity = SunEccentricity(depth=0.05) if eccentricity is None else eccentricity
    foundation = {"fillet_foundation": options.fillet_foundation}
    g = gearset
    short = np.linspace(0.0, 5 * 2 * math.pi / g.ring_teeth, samples)
    sun = mesh_stiffness_per_planet(g, "sun_planet", short, **foundation)[0]
    ring = mesh_stiffness_per_planet(g, "ring_planet", short, **foundation)[0]
    period = np.linspace(0.0, g.excitation_period, samples)
    healthy = mesh_stiffness_per_planet(g, "sun_planet", period, **foundation)
    faulty = mesh_stiffness_per_planet(g, "sun_planet", period, fault=fault, **foundation)
    eccentric = eccentric_sun_planet_stiffness(g, period, eccentricity, **foundation)
    both = eccentric_sun_planet_stiffness(g, period, eccentricity, fault=fault, **foundation)
    return {
        "fig2_sun_planet_stiffness.png": figure_2_sun_planet(short, sun),
        "fig3_ring_planet_stiffness.png": figure_3_ring_planet(short, ring),
        "fig4_fault_stiffness.png": figure_4_fault(period, healthy[0], faulty[0]),
        "fig7_eccentric_sun.png": figure_7_eccentric_sun(period, eccentric, healthy=healthy),
        "fig8_eccentric_faulty_sun.png": figure_8_eccentric_faulty_sun(
            period, both, healthy=healthy
        ),
    }
