"""IAS figures in the manner of the paper's Figs. 9-12, one panel per condition.

Each function takes a list of panels and returns a :class:`matplotlib.figure.Figure` (write it
with :func:`planetias.scenarios.reports.figure_io.save_figure`). With several panels they are
stacked
and labelled (a), (b), ... as in the paper, whose figures show the four conditions healthy,
localized fault, eccentricity and both:

* :func:`ias_waveform_figure`: IAS fluctuation over the first revolutions (Fig. 9), with a
  zoom on one abnormal period beside each panel;
* :func:`order_spectrum_figure`: order spectrum with the mesh harmonics and their abnormal
  sidebands marked (Fig. 10);
* :func:`envelope_figure`: envelope order spectrum with the abnormal-order harmonics marked
  (Fig. 11);
* :func:`reconstruction_figure`: the abnormal-preserving reconstruction (Fig. 12).

matplotlib is imported inside the functions, so importing this module costs nothing; no
backend is selected (the command line chooses one, a notebook has its own).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from .figure_io import new_figure

__all__ = [
    "envelope_figure",
    "ias_waveform_figure",
    "order_spectrum_figure",
    "reconstruction_figure",
]

_DPI = 130
_WIDTH = 9.0
_PANEL_HEIGHT = 2.3


def _label(i: int, n: int, title: str) -> str:
    """``(a) title``, ``(b) title``, ... for several panels, unless the title has its letter."""
    if n == 1 or re.match(r"\s*\([a-z]\)\s", str(title)):
        return str(title)
    return f"({chr(ord('a') + i)}) {title}"


def _axes(n: int, suptitle: str | None, columns: int = 1, widths=None, ax=None):
    if ax is not None:  # one panel into the caller's axes
        if n != 1 or columns != 1:
            raise ValueError(f"ax= draws one panel without a zoom, got {n} panel(s)")
        if suptitle:
            ax.set_title(suptitle)
        return ax.get_figure(), np.array([ax])
    fig = new_figure(_WIDTH, _PANEL_HEIGHT * n + (0.4 if suptitle else 0.0), dpi=_DPI)
    axes = fig.subplots(
        n,
        columns,
        sharex="col",
        squeeze=False,
        gridspec_kw=None if widths is None else {"width_ratios": widths},
    )
    if suptitle:
        fig.suptitle(suptitle)
    return fig, axes if columns > 1 else axes[:, 0]


def _check_panels(panels: Sequence, width: int, what: str) -> list:
    panels = list(panels)
    if not panels:
        raise ValueError(f"no panels to draw: give a list of {what}")
    for i, panel in enumerate(panels):
        if not isinstance(panel, (tuple, list)) or len(panel) != width:
            raise ValueError(f"panels[{i}] must be a tuple {what}, got {panel!r:.80}")
    return panels


def _spectrum(i: int, spectrum: Any) -> tuple[np.ndarray, np.ndarray]:
    orders = np.asarray(getattr(spectrum, "orders", None), dtype=float)
    amplitude = np.asarray(getattr(spectrum, "amplitude", None), dtype=float)
    if orders.ndim != 1 or amplitude.shape != orders.shape:
        raise ValueError(
            f"panels[{i}] needs an OrderSpectrum of one record (orders and amplitude of the "
            f"same 1-D shape), got shapes {orders.shape} and {amplitude.shape}"
        )
    return orders, amplitude


def _curve(i: int, angle: Any, signal: Any) -> tuple[np.ndarray, np.ndarray]:
    angle = np.asarray(angle, dtype=float)
    signal = np.asarray(signal, dtype=float)
    if angle.ndim != 1 or signal.shape != angle.shape or angle.size < 2:
        raise ValueError(
            f"panels[{i}]: angle and signal must be 1-D of the same length >= 2, got shapes "
            f"{angle.shape} and {signal.shape}"
        )
    return angle, signal


def _at(orders: np.ndarray, amplitude: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """Amplitude of the bin nearest to each wanted order."""
    resolution = orders[1] - orders[0] if orders.size > 1 else 1.0
    idx = np.clip(np.rint(wanted / resolution).astype(int), 0, orders.size - 1)
    return amplitude[idx]


def _multiples(base: float, top: float) -> np.ndarray:
    return base * np.arange(1, math.floor(top / base * (1 + 1e-12)) + 1)


def _orders(orders: Any) -> tuple[float, float]:
    """``(O_m, O_as)`` from a CharacteristicOrders (``.mesh``, ``.sun_fault``)."""
    try:
        mesh, abnormal = float(orders.mesh), float(orders.sun_fault)
    except (AttributeError, TypeError, ValueError):
        raise ValueError(
            f"orders must have .mesh and .sun_fault (a CharacteristicOrders), got {orders!r:.80}"
        ) from None
    if not (mesh > 0 and abnormal > 0 and math.isfinite(mesh) and math.isfinite(abnormal)):
        raise ValueError(f"orders: mesh={mesh!r} and sun_fault={abnormal!r} must be positive")
    return mesh, abnormal


def order_spectrum_figure(
    panels: Sequence,
    orders: Any,
    *,
    max_order: float | None = None,
    n_sidebands: int = 3,
    title: str | None = None,
    ax=None,
):
    """Order spectra with the mesh harmonics and their abnormal sidebands marked (Fig. 10).

    Parameters
    ----------
    panels : sequence of (str, OrderSpectrum)
        Title and spectrum of each panel (e.g. ``AbnormalAnalysis.spectrum``).
    orders : CharacteristicOrders
        The gear set's orders (:func:`planetias.model.orders.characteristic_orders`): the
        harmonics of ``O_m = orders.mesh`` are drawn as dashed lines, the sidebands
        ``h O_m +/- k O_as`` (``O_as = orders.sun_fault``, ``k = 1..n_sidebands``) marked with
        triangles.
    max_order : float, optional
        Right end of the order axis [cycles/rev]; default just past the upper sidebands of
        the fourth mesh harmonic, ``4 O_m + (n_sidebands + 1/2) O_as``, so that the 4x line
        and its sidebands stand inside the axes.
    n_sidebands : int, optional
        Sidebands marked on each side of each mesh harmonic.
    title : str, optional
        Title over all panels.
    ax : matplotlib.axes.Axes, optional
        Draw the one panel (no zoom) into these axes instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        A new figure, or that of ``ax``.
    """
    mesh_order, abnormal_order = _orders(orders)
    if max_order is None:
        top = 4 * mesh_order + (n_sidebands + 0.5) * abnormal_order
    else:
        top = float(max_order)
    mesh = _multiples(mesh_order, top)
    k = np.arange(1, n_sidebands + 1)
    sidebands = np.concatenate([h + s * k * abnormal_order for h in mesh for s in (-1, 1)])
    return _spectrum_panels(
        panels,
        top=top,
        lines=(mesh, {"color": "C3", "ls": "--", "lw": 0.7, "alpha": 0.7}, "mesh harmonics"),
        marks=(
            sidebands[(sidebands > 0) & (sidebands <= top)],
            "C2",
            f"sidebands ± k·{abnormal_order:g} (k ≤ {n_sidebands})",
        ),
        ylabel="amplitude [rad/s]",
        title=title,
        legend="upper left",
        ax=ax,
    )


def _spectrum_panels(panels, *, top, lines, marks, ylabel, title, legend, ax=None):
    """Stacked spectra up to ``top`` with vertical ``lines`` and triangle ``marks``.

    ``lines`` is ``(orders, line style, label)``, ``marks`` ``(orders, colour, label)``; each
    mark sits on the amplitude of the nearest bin.
    """
    panels = _check_panels(panels, 2, "(title, OrderSpectrum)")
    line_orders, style, line_label = lines
    mark_orders, colour, mark_label = marks
    fig, axes = _axes(len(panels), title, ax=ax)
    for i, (ax, (name, spectrum)) in enumerate(zip(axes, panels, strict=True)):
        bins, amplitude = _spectrum(i, spectrum)
        shown = (bins > 0) & (bins <= top)
        ax.plot(bins[shown], amplitude[shown], lw=0.7, color="C0")
        for j, order in enumerate(line_orders):
            ax.axvline(order, label=None if j else line_label, **style)
        if mark_orders.size:
            at = _at(bins, amplitude, mark_orders)
            ax.plot(mark_orders, at, "v", ms=3.5, color=colour, label=mark_label)
        ax.set_title(_label(i, len(panels), name), loc="left", fontsize=10)
        ax.set_ylabel(ylabel)
        ax.set_xlim(0, top)
        if i == 0:
            ax.legend(loc=legend, fontsize=8)
    axes[-1].set_xlabel("order [cycles per carrier revolution]")
    return fig


def envelope_figure(
    panels: Sequence,
    orders: Any,
    *,
    max_order: float | None = None,
    title: str | None = None,
    ax=None,
):
    """Envelope order spectra with the abnormal-order harmonics marked (Fig. 11).

    Parameters
    ----------
    panels : sequence of (str, OrderSpectrum)
        Title and envelope spectrum of each panel (``AbnormalAnalysis.envelope_spectrum``).
    orders : CharacteristicOrders
        The gear set's orders: the harmonics ``k O_as`` of ``O_as = orders.sun_fault`` are
        marked.
    max_order : float, optional
        Right end of the order axis [cycles/rev]; default ten abnormal harmonics.
    title : str, optional
        Title over all panels.
    ax : matplotlib.axes.Axes, optional
        Draw the one panel (no zoom) into these axes instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        A new figure, or that of ``ax``.
    """
    _, abnormal_order = _orders(orders)
    top = 10.5 * abnormal_order if max_order is None else float(max_order)
    harmonics = _multiples(abnormal_order, top)
    return _spectrum_panels(
        panels,
        top=top,
        lines=(
            harmonics,
            {"color": "C1", "ls": ":", "lw": 0.8, "alpha": 0.8},
            f"k·{abnormal_order:g} (abnormal order)",
        ),
        marks=(harmonics, "C1", None),
        ylabel="envelope amplitude [rad/s]",
        title=title,
        legend="upper right",
        ax=ax,
    )


def _zoom_window(angle: np.ndarray, period: float) -> tuple[float, float]:
    """The first whole ``period`` of carrier angle [rad] that starts on a multiple of it."""
    start = math.ceil(angle[0] / period - 1e-9) * period
    if start + period > angle[-1]:
        start = angle[0]
    return start, start + period


def _angle_panels(panels, *, revolutions, remove_mean, ylabel, title, zoom=None, ax=None):
    panels = _check_panels(panels, 3, "(title, angle [rad], signal)")
    if zoom is not None and not (math.isfinite(zoom) and zoom > 0):
        raise ValueError(f"abnormal_period={zoom!r} must be a positive carrier angle [rad]")
    if zoom is not None and ax is not None:
        raise ValueError("ax= draws one panel without a zoom: give abnormal_period=None")
    if zoom is None:
        fig, axes = _axes(len(panels), title, ax=ax)
        zooms = [None] * len(panels)
    else:
        fig, grid = _axes(len(panels), title, columns=2, widths=(3, 1))
        axes, zooms = grid[:, 0], grid[:, 1]
    right = 0.0
    for i, (ax, (name, angle, signal)) in enumerate(zip(axes, panels, strict=True)):
        angle, signal = _curve(i, angle, signal)
        if remove_mean:
            signal = signal - signal.mean()
        shown = slice(None)
        if revolutions is not None:
            shown = angle <= angle[0] + 2 * math.pi * float(revolutions)
        ax.plot(angle[shown], signal[shown], lw=0.6, color="C0")
        end = float(angle[shown][-1])
        right = max(right, end)
        for turn in range(1, math.floor(end / (2 * math.pi)) + 1):
            ax.axvline(2 * math.pi * turn, color="0.8", lw=0.5, zorder=0)
        ax.set_title(_label(i, len(panels), name), loc="left", fontsize=10)
        ax.set_ylabel(ylabel)
        if zooms[i] is not None:
            low, high = _zoom_window(angle, zoom)
            inside = (angle >= low) & (angle <= high)
            zooms[i].plot(angle[inside], signal[inside], lw=0.7, color="C0")
            zooms[i].set_xlim(low, high)
            zooms[i].sharey(ax)
            zooms[i].tick_params(labelleft=False)
            ax.axvspan(low, high, color="C1", alpha=0.25, lw=0, zorder=0)
            zooms[i].set_title(f"one abnormal period ({zoom:.3g} rad)", loc="left", fontsize=9)
    axes[-1].set_xlim(0, right)
    axes[-1].set_xlabel("carrier angle [rad]")
    if zooms[-1] is not None:
        zooms[-1].set_xlabel("carrier angle [rad]")
    return fig


def ias_waveform_figure(
    panels: Sequence,
    revolutions: float | None = 5.0,
    *,
    remove_mean: bool = True,
    abnormal_period: float | None = None,
    title: str | None = None,
    ax=None,
):
    """IAS fluctuation over the first ``revolutions`` carrier turns (Fig. 9: 5 turns, 31.4 rad).

    Parameters
    ----------
    panels : sequence of (str, ndarray, ndarray)
        Title, carrier angle [rad] and IAS [rad/s] of each panel (e.g. ``EncoderIAS.angle``
        and ``.speed``).
    revolutions : float or None, optional
        Carrier revolutions shown from the first sample (None: all).
    remove_mean : bool, optional
        Subtract each signal's mean, as the paper does (default True).
    abnormal_period : float, optional
        With it, each panel gets a zoom beside it on one period of this carrier angle [rad]
        (one abnormal period ``2 pi / O_as``, shaded in the full trace), where a fault's
        once-per-period impact can be seen: over five revolutions the mesh vibration fills
        the trace.
    title : str, optional
        Title over all panels.
    ax : matplotlib.axes.Axes, optional
        Draw the one panel (no zoom) into these axes instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        A new figure, or that of ``ax``.
    """
    return _angle_panels(
        panels,
        revolutions=revolutions,
        remove_mean=remove_mean,
        ylabel="IAS − mean [rad/s]" if remove_mean else "IAS [rad/s]",
        title=title,
        zoom=abnormal_period,
        ax=ax,
    )


def reconstruction_figure(
    panels: Sequence,
    revolutions: float | None = 5.0,
    *,
    title: str | None = None,
    ax=None,
):
    """Abnormal-preserving reconstructions (Fig. 12).

    Parameters
    ----------
    panels : sequence of (str, ndarray, ndarray)
        Title, carrier angle [rad] and reconstructed IAS [rad/s]
        (``AbnormalReconstruction.signal``) of each panel.
    revolutions : float or None, optional
        Carrier revolutions shown from the first sample (None: all).
    title : str, optional
        Title over all panels.
    ax : matplotlib.axes.Axes, optional
        Draw the one panel (no zoom) into these axes instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        A new figure, or that of ``ax``.
    """
    return _angle_panels(
        panels,
        revolutions=revolutions,
        remove_mean=False,
        ylabel="reconstructed IAS [rad/s]",
        title=title,
        ax=ax,
    )
