"""Figures of a batch and of a fleet's trends.

* :func:`batch_figure`: the verdicts per gearbox (stacked counts, failures included) and each
  recording's estimates with their 95 % intervals: a panel for each quantity the rows hold
  (the tooth stiffness loss, Eq. 14's depth for ``paper/*``, the sun's offset for
  ``realistic/*``), none for the others;
* :func:`trend_figure`: each gearbox's estimates over time with their intervals, the changes
  that the intervals cannot explain circled, again only the quantities the rows hold.

Counts sit on integer ticks, legends beside the axes (off the data). matplotlib is imported
inside the functions; each returns its :class:`matplotlib.figure.Figure` (with an Agg canvas,
no pyplot, no backend switched) and the command writes it
(:func:`.figure_io.save_figure`, or with its other files as a set).
"""

from __future__ import annotations

__all__ = ["batch_figure", "held_quantities", "trend_figure"]

_DPI = 120
_QUANTITIES = (
    ("tooth_stiffness_loss", "tooth stiffness loss [-]"),
    ("eccentricity_depth", "eccentricity depth [-]"),
    ("eccentricity_offset_um", "sun offset [um]"),
)


def held_quantities(rows: list[dict]) -> list[tuple[str, str]]:
    """The estimates (name, axis label) at least one row holds a value of."""
    return [(n, label) for n, label in _QUANTITIES if any(r.get(n) is not None for r in rows)]


def _legend_beside(ax) -> None:
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)


def _figure(rows: int, columns: int, size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=size, layout="constrained", dpi=_DPI)
    FigureCanvasAgg(figure)
    return figure, figure.subplots(rows, columns, squeeze=False)


def _interval(ax, xs, rows, name, **style):
    import numpy as np

    points = [(x, r) for x, r in zip(xs, rows, strict=True) if r.get(name) is not None]
    if not points:
        return
    x = np.array([p[0] for p in points], dtype=float)
    value = np.array([p[1][name] for p in points])
    lo = np.array(
        [
            p[1][f"{name}_lo"] if p[1][f"{name}_lo"] is not None else v
            for p, v in zip(points, value, strict=True)
        ]
    )
    hi = np.array(
        [
            p[1][f"{name}_hi"] if p[1][f"{name}_hi"] is not None else v
            for p, v in zip(points, value, strict=True)
        ]
    )
    ax.errorbar(x, value, yerr=[value - lo, hi - value], fmt="o", ms=4, capsize=3, **style)


def _label(row: dict) -> str:
    return "error" if row["status"] != "ok" else (row["verdict"] or "error")


def batch_figure(rows: list[dict]):
    """Verdicts per gearbox and the estimates each recording holds (``summary.png``).

    Returns
    -------
    matplotlib.figure.Figure
        A counts panel, then one panel per quantity some identified row holds a value of
        (:func:`held_quantities`).
    """
    import numpy as np
    from matplotlib.ticker import MaxNLocator

    done = [r for r in rows if r["status"] == "ok"]
    held = held_quantities(done)
    figure, axes = _figure(1, 1 + len(held), (4.4 * (1 + len(held)) + 1.2, 4.2))
    counts_ax, *estimate_axes = axes[0]
    gearboxes = sorted({r["gearbox"] or "" for r in rows})
    labels = sorted({_label(r) for r in rows})
    bottom = np.zeros(len(gearboxes))
    for k, label in enumerate(labels):
        counts = np.array(
            [
                sum(1 for r in rows if (r["gearbox"] or "") == g and _label(r) == label)
                for g in gearboxes
            ]
        )
        color = "0.6" if label == "error" else f"C{k}"
        counts_ax.bar(gearboxes, counts, bottom=bottom, label=label, color=color)
        bottom += counts
    counts_ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    counts_ax.set_ylabel("recordings")
    counts_ax.set_title("verdicts per gearbox")
    if labels:
        _legend_beside(counts_ax)
    xs = np.arange(len(done))
    for ax, (name, label) in zip(estimate_axes, held, strict=True):
        _interval(ax, xs, done, name, color="C3")
        ax.set_xticks(xs, [r["name"] for r in done], rotation=90, fontsize=6)
        ax.set_ylabel(label)
        ax.set_title(f"{label.split(' [')[0]}, 95 % intervals")
    return figure


def trend_figure(trends: dict):
    """Each gearbox's estimates over time (``trend.png``); ``trends`` from
    :func:`~planetias.scenarios.batch.trend.gearbox_trends`.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per quantity some row holds (:func:`held_quantities`); one panel saying
        so when none does (a batch run with ``--diagnose-only``).
    """
    held = held_quantities([r for rows in trends.values() for r in rows])
    figure, axes = _figure(max(len(held), 1), 1, (10, 3.0 * max(len(held), 1)))
    if not held:
        ax = axes[0][0]
        ax.text(0.5, 0.5, "no estimates (--diagnose-only?)", ha="center", color="0.4")
        ax.set_axis_off()
        return figure
    for (ax,), (name, label) in zip(axes, held, strict=True):
        for k, (gearbox, rows) in enumerate(sorted(trends.items())):
            xs = [r["_t"] for r in rows]
            _interval(ax, xs, rows, name, color=f"C{k}", label=gearbox)
            flagged = [(r["_t"], r[name]) for r in rows if name in r["_flags"]]
            if flagged:
                ax.scatter(
                    *zip(*flagged, strict=True),
                    s=160,
                    facecolors="none",
                    edgecolors="C3",
                    linewidths=1.5,
                )
        ax.set_ylabel(label)
        if ax.get_legend_handles_labels()[0]:
            _legend_beside(ax)
    axes[-1][0].set_xlabel("time (the manifest's; ISO dates as seconds since 1970)")
    axes[0][0].set_title(
        "estimates over time, 95 % intervals; circled: a change the intervals cannot explain"
    )
    return figure
