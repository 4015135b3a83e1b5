"""The figure of a baseline: what it tuned, and how closely the tuned model meets each
recording. matplotlib is imported inside the function; the figure is returned."""

from __future__ import annotations

import math
from typing import Any

from .figure_io import panels

__all__ = ["baseline_figure"]


def baseline_figure(result, ax: Any = None):
    """Two panels: each fitted value's ratio to the scenario's with its 95 % interval (filled
    markers tuned on their own, open ones only in combination), and each recording's residual
    over its noise (1: explained to the noise); a third where planets' position errors were
    fitted: each in degrees against the scenario's.

    Parameters
    ----------
    result : BaselineResult
    ax : None, Figure or two axes (three where position errors were fitted)
    """
    positions = [v for v in result.tuned if v.additive]
    if positions:
        figure, (values_ax, records_ax, positions_ax) = panels(ax, 3, 10.0, 6.3)
        _positions(positions_ax, positions)
    else:
        figure, (values_ax, records_ax) = panels(ax, 2, 10.0, 4.2)
    tuned = [v for v in result.tuned if not v.additive]
    ys = range(len(tuned))
    for y, v in zip(ys, tuned, strict=True):
        low, high = (b / v.scenario for b in v.interval95)
        ratio = v.estimate / v.scenario
        filled = v.kind == "tuned"
        values_ax.plot([low, high], [y, y], color="C0" if filled else "0.5", lw=2)
        values_ax.plot(
            [ratio],
            [y],
            "o",
            color="C0" if filled else "0.5",
            markerfacecolor="C0" if filled else "white",
        )
    values_ax.axvline(1.0, color="0.3", lw=0.8, ls="--")
    values_ax.set_yticks(list(ys), [v.name for v in tuned], fontsize=8)
    values_ax.set_xscale("log")
    values_ax.set_xlabel("tuned / scenario value [-] (95 % interval)")
    values_ax.set_title("filled: told on its own; open: only in combination", fontsize=9)
    if not tuned:
        values_ax.text(
            0.5, 0.5, "nothing could be tuned", ha="center", transform=values_ax.transAxes
        )
    records = list(result.records)
    xs = range(len(records))
    records_ax.bar(list(xs), [r.residual_over_noise for r in records], color="C1")
    records_ax.axhline(1.0, color="0.3", lw=0.8, ls="--")
    labels = [f"{r.source.rsplit('/', 1)[-1]}\n{r.load_torque:g} N m" for r in records]
    records_ax.set_xticks(list(xs), labels, fontsize=7, rotation=30, ha="right")
    records_ax.set_ylabel("residual / noise [-]")
    ratio = result.residual_over_noise
    records_ax.set_title(
        f"tuned model: {ratio:.3g} times the noise overall"
        if math.isfinite(ratio)
        else "tuned model",
        fontsize=9,
    )
    return figure


def _positions(ax, positions) -> None:
    """The planets' position errors [deg] with their 95 % intervals, the scenario's as a tick."""
    for y, v in enumerate(positions):
        low, high = (math.degrees(b) for b in v.interval95)
        filled = v.kind == "tuned"
        ax.plot([low, high], [y, y], color="C2" if filled else "0.5", lw=2)
        ax.plot(
            [math.degrees(v.estimate)],
            [y],
            "o",
            color="C2" if filled else "0.5",
            markerfacecolor="C2" if filled else "white",
        )
        ax.plot([math.degrees(v.scenario)], [y], "|", color="0.2", ms=12)
    ax.set_yticks(range(len(positions)), [v.name for v in positions], fontsize=8)
    ax.set_xlabel("planet position error [deg] (95 %; bar: the scenario's)")
