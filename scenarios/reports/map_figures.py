"""Heat maps of :func:`planetias.scenarios.reports.discriminant_map.discriminant_map`.

One figure per torque balance and eccentricity model: the reconstructed kurtosis over sun
offset x fault size, each cell marked right or wrong for the paper's rule. matplotlib is
imported only when drawing, through its object-oriented ``Figure`` (no pyplot, no backend
chosen here).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["write_map_figures"]


def write_map_figures(result: dict, out_dir) -> list[Path]:
    """Draw ``map_<balance>_<model>.png`` for every map of ``result`` into ``out_dir``."""
    from matplotlib.figure import Figure

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    offsets, faults = result["offsets_um"], result["faults"]
    paths = []
    for balance, by_model in result["maps"].items():
        for model_name, cells in by_model.items():
            kurtosis = np.array(cells["kurtosis_reconstructed"], dtype=float)
            right = np.array(cells["rule_right"], dtype=bool)
            fig = Figure(figsize=(6.4, 4.8))
            ax = fig.add_subplot()
            image = ax.imshow(kurtosis, origin="lower", cmap="viridis", aspect="auto")
            fig.colorbar(image, ax=ax, label="reconstructed kurtosis")
            for i in range(len(offsets)):
                for j in range(len(faults)):
                    ax.text(
                        j,
                        i,
                        "ok" if right[i, j] else "WRONG",
                        ha="center",
                        va="center",
                        color="white" if right[i, j] else "red",
                        fontsize=8,
                        fontweight="bold",
                    )
            ax.set_xticks(range(len(faults)), [f"{f:g}" for f in faults])
            ax.set_yticks(range(len(offsets)), [f"{e:g}" for e in offsets])
            ax.set_xlabel("fault: stiffness loss of sun tooth 0 [-]")
            ax.set_ylabel("sun offset e [um]")
            ax.set_title(
                f"{balance}, {model_name}: rule 'kurtosis > {result['kurtosis_threshold']:g}: "
                f"fault' right in {int(right.sum())}/{right.size}"
            )
            path = out / f"map_{balance}_{model_name}.png"
            fig.savefig(path, dpi=120, bbox_inches="tight")
            paths.append(path)
    return paths
