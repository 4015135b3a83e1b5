"""Figures of an identification: the fit, its residual, the estimates with their intervals.

* :func:`fit_figure`: measured and predicted carrier IAS (the period average against the
  periodic orbit, or the whole record in multiple shooting) and the residual below (on a
  given Figure or two given axes too);
* :func:`residual_figure`: the residual's order spectrum with the abnormal and mesh orders
  marked, beside the noise floor expected from the recording's scatter;
* :func:`estimates_figure`: the condition's estimates with their 95 % intervals and the
  evidence of each candidate model (BIC weights);
* :func:`quality_figure`: for a recording refused as too noisy or too short, the order
  spectrum of its period average against the noise floor, with the SNR at the abnormal and
  mesh orders.

Each returns a :class:`matplotlib.figure.Figure` (the single-panel ones draw into a given
``ax`` instead); none saves or selects a backend (write with
:func:`planetias.scenarios.reports.figure_io.save_figure`). matplotlib is imported only when
drawing.
"""

from __future__ import annotations

import math

import numpy as np

from .figure_io import new_figure, panels

__all__ = ["estimates_figure", "fit_figure", "quality_figure", "residual_figure"]

_DPI = 130


def _figure_and_axes(ax, height: float = 3.4):
    """``(figure, axes)``: a new 9 in wide figure, or the figure of the given axes."""
    if ax is not None:
        return ax.get_figure(), ax
    fig = new_figure(9.0, height, dpi=_DPI)
    return fig, fig.subplots()


def _legend_above(ax) -> None:
    """The legend above the axes, right-aligned, so that it never covers the data (the title
    goes left)."""
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncols=2, fontsize=8, frameon=False)


def _orders(samples: int, ppr: int) -> np.ndarray:
    return np.fft.rfftfreq(samples, 1.0 / ppr)


def _amplitude(x: np.ndarray) -> np.ndarray:
    spectrum = 2.0 * np.abs(np.fft.rfft(x - x.mean())) / x.size
    spectrum[0] = 0.0
    return spectrum


def fit_figure(result, title: str = "", *, ax=None):
    """Measured against predicted carrier IAS, and the residual [rad/s] below (a Figure).

    ``ax``: None (a new figure), a Figure to draw the two panels on, or two axes
    (:func:`.figure_io.panels`).
    """
    curves = result.fit_curves
    angle = np.asarray(curves["angle"])
    fig, (top, bottom) = panels(ax, 2, 9.0, 5.2, sharex=True)
    mean = float(np.mean(curves["measured"]))
    what = "period average" if result.mode == "periodic" else "record"
    top.plot(angle, curves["measured"] - mean, lw=0.7, color="0.35", label=f"measured ({what})")
    top.plot(angle, curves["predicted"] - mean, lw=0.8, color="C3", label=f"{result.verdict} model")
    top.set_ylabel("carrier IAS − mean [rad/s]")
    _legend_above(top)
    top.set_title(title or f"identified: {result.verdict}", loc="left")
    bottom.plot(angle, curves["residual"], lw=0.6, color="C0")
    bottom.axhline(0.0, color="0.6", lw=0.5)
    bottom.set_ylabel("residual [rad/s]")
    bottom.set_xlabel("carrier angle [rad]")
    bottom.set_xlim(angle[0], angle[-1])
    bottom.text(
        0.01,
        0.95,
        f"rms {result.residual_rms:.3g} rad/s per interval over the record; noise "
        f"{result.quality.noise_rms:.3g}",
        transform=bottom.transAxes,
        va="top",
        fontsize=8,
    )
    return fig


def residual_figure(result, ppr: int, *, ax=None):
    """The residual's order spectrum with the abnormal and mesh orders and the noise floor.

    ``ppr`` is the encoder's lines per carrier revolution; returns the Figure (that of
    ``ax`` when given).
    """
    residual = np.asarray(result.fit_curves["residual"])
    orders = _orders(residual.size, ppr)
    amplitude = _amplitude(residual)
    q = result.quality
    noise = q.average_noise_rms if result.mode == "periodic" else q.noise_rms
    floor = 2.0 * noise / math.sqrt(residual.size)
    fig, ax = _figure_and_axes(ax)
    ax.semilogy(orders[1:], np.maximum(amplitude[1:], 1e-12), lw=0.6, color="C0")
    ax.axhline(floor, color="0.4", ls="--", lw=0.8, label="noise floor (rms at one order)")
    for height, (order, name) in zip(
        (0.97, 0.88), ((q.abnormal_order, "abnormal"), (q.mesh_order, "mesh")), strict=True
    ):
        ax.axvline(order, color="C3", lw=0.6, alpha=0.7)
        ax.text(
            order,
            height,
            f" {name} {order:g}",
            color="C3",
            va="top",
            fontsize=8,
            transform=ax.get_xaxis_transform(),
        )
    ax.set_xlabel("order [1/rev of the carrier]")
    ax.set_ylabel("residual amplitude [rad/s]")
    ax.set_xlim(0, orders[-1])
    _legend_above(ax)
    ax.set_title("residual order spectrum: what the model leaves", loc="left")
    return fig


def _interval_panel(ax, estimate, label: str, truth_hint: str = "") -> None:
    value = estimate.value
    if estimate.ci95 is None or value is None:
        ax.text(0.5, 0.5, "not identifiable", ha="center", va="center", transform=ax.transAxes)
        ax.set_yticks([])
        ax.set_title(label, fontsize=9)
        return
    low, high = estimate.ci95
    errors = [[max(value - low, 0.0)], [max(high - value, 0.0)]]  # a value at its bound
    ax.errorbar([value], [0], xerr=errors, fmt="o", color="C3", capsize=5)
    ax.set_yticks([])
    std = "" if estimate.std is None else f" ± {estimate.std:.3g}"
    ax.set_title(f"{label}: {value:.4g}{std}  [{low:.4g}, {high:.4g}]{truth_hint}", fontsize=9)
    low, high = min(low, value), max(high, value)
    pad = max(high - low, 1e-9) * 0.6
    ax.set_xlim(low - pad, high + pad)


def estimates_figure(result):
    """The condition's estimates with 95 % intervals, and the candidates' BIC weights."""
    fig = new_figure(8.0, 6.4, dpi=_DPI)
    axes = fig.subplots(4, 1)
    est = result.estimates
    _interval_panel(axes[0], est["tooth_stiffness_loss"], "tooth stiffness loss [-]")
    if "eccentricity_offset_um" in est:
        _interval_panel(axes[1], est["eccentricity_offset_um"], "sun offset [um]")
    else:
        _interval_panel(axes[1], est["eccentricity_depth"], "eccentricity depth [-]")
    phase = est["eccentricity_phase_deg"]
    period = result.symmetry.phase_period_deg
    # the note says when every phase is told apart (no symmetry, or an asymmetric carrier)
    modulo = "" if "every phase" in phase.note else f", modulo {period:g}"
    _interval_panel(axes[2], phase, f"eccentricity phase [deg{modulo}]")
    names = [e.candidate for e in result.evidence]
    weights = [e.bic_weight for e in result.evidence]
    deltas = [e.delta_bic for e in result.evidence]
    bars = axes[3].bar(
        names, weights, color=["C3" if n == result.verdict else "0.6" for n in names]
    )
    for bar, delta in zip(bars, deltas, strict=True):
        axes[3].text(
            bar.get_x() + bar.get_width() / 2,
            bar.get_height(),
            f"ΔBIC {delta:.3g}",
            ha="center",
            va="bottom",
            fontsize=8,
        )
    axes[3].set_ylim(0, 1.15)
    axes[3].set_ylabel("BIC weight")
    axes[3].set_title(f"verdict: {result.verdict} ({result.criterion.upper()})", fontsize=9)
    return fig


def quality_figure(quality, average, ppr: int, *, ax=None):
    """Order spectrum of a refused recording's period average against its noise floor.

    ``average`` is the period average [rad/s] (or None), ``ppr`` the lines per carrier
    revolution; returns the Figure (that of ``ax`` when given).
    """
    fig, ax = _figure_and_axes(ax)
    if average is not None:
        amplitude = _amplitude(np.asarray(average))
        orders = _orders(len(average), ppr)
        ax.semilogy(orders[1:], np.maximum(amplitude[1:], 1e-12), lw=0.6, color="C0")
        floor = 2.0 * quality.average_noise_rms / math.sqrt(len(average))
        ax.axhline(floor, color="0.4", ls="--", lw=0.8, label="noise floor")
        # beside the axes: the refusal's reason, the title, spans the space above
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    for height, (order, name, snr) in zip(
        (0.97, 0.88),
        (
            (quality.abnormal_order, "abnormal", quality.snr_abnormal),
            (quality.mesh_order, "mesh", quality.snr_mesh),
        ),
        strict=True,
    ):
        ax.axvline(order, color="C3", lw=0.6)
        ax.text(
            order,
            height,
            f" {name}: SNR {snr:.2f}",
            color="C3",
            va="top",
            fontsize=8,
            transform=ax.get_xaxis_transform(),
        )
    ax.set_xlabel("order [1/rev of the carrier]")
    ax.set_ylabel("period-average amplitude [rad/s]")
    ax.set_title(quality.reason or "recording quality", fontsize=8, wrap=True)
    return fig
