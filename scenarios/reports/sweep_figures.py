"""The figure of a sweep (``sweep.png``): the verdict and the indicators over the grid.

One grid key: the reconstructed kurtosis and the SER at the mesh order against the key's
values, each point labelled with its verdict. Two keys: the map of verdicts over the two
keys (a discriminant map), each cell holding its reconstructed kurtosis. More keys: no
figure. matplotlib is imported inside the function and draws on a ``Figure`` with the Agg
canvas (no pyplot, no backend switched).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["sweep_figure"]

_DPI = 120


def _axis(values: list[str]):
    try:
        return [float(v) for v in values], True
    except ValueError:
        return list(range(len(values))), False


def sweep_figure(rows: list[dict], keys: list[str], path: str | Path) -> Path | None:
    """Draw ``sweep.png`` for one or two grid keys; None (nothing drawn) for more."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if len(keys) not in (1, 2) or not rows:
        return None
    figure = Figure(figsize=(8, 4.8), layout="constrained")
    FigureCanvasAgg(figure)
    ax = figure.subplots()
    if len(keys) == 1:
        (key,) = keys
        values = [r[key] for r in rows]
        xs, numeric = _axis(values)
        for name, style in (("kurtosis_reconstructed", "o-"), ("ser_1", "s--")):
            ys = [r[name] if r[name] is not None else float("nan") for r in rows]
            ax.plot(xs, ys, style, label=name.replace("_", " "))
        for x, r in zip(xs, rows, strict=True):
            label = r["verdict"] if r["status"] == "ok" else "error"
            ax.annotate(
                label,
                (x, 0),
                xycoords=("data", "axes fraction"),
                rotation=90,
                fontsize=7,
                va="bottom",
                ha="center",
                color="0.3",
            )
        if not numeric:
            ax.set_xticks(xs, values)
        ax.set_xlabel(key)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        ax.set_title("sweep: indicators and verdicts")
    else:
        first, second = keys
        columns = list(dict.fromkeys(r[first] for r in rows))
        lines = list(dict.fromkeys(r[second] for r in rows))
        verdicts = sorted({(r["verdict"] if r["status"] == "ok" else "error") or "?" for r in rows})
        grid = [[float("nan")] * len(columns) for _ in lines]
        for r in rows:
            verdict = (r["verdict"] if r["status"] == "ok" else "error") or "?"
            i, j = lines.index(r[second]), columns.index(r[first])
            grid[i][j] = verdicts.index(verdict)
            kurtosis = r["kurtosis_reconstructed"]
            text = "—" if kurtosis is None else f"{kurtosis:.3g}"
            ax.text(j, i, text, ha="center", va="center", fontsize=7)
        image = ax.imshow(grid, origin="lower", cmap="tab10", vmin=0, vmax=9, aspect="auto")
        ax.set_xticks(range(len(columns)), columns)
        ax.set_yticks(range(len(lines)), lines)
        ax.set_xlabel(first)
        ax.set_ylabel(second)
        handles = [
            ax.scatter([], [], marker="s", color=image.cmap(image.norm(k)), label=v)
            for k, v in enumerate(verdicts)
        ]
        ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1))
        ax.set_title("verdict map (cell: reconstructed kurtosis)")
    figure.savefig(path, dpi=_DPI)
    return Path(path)
