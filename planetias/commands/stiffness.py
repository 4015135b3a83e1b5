"""``planetias stiffness SCENARIO``: mesh-stiffness summary and figures (Figs. 2-4, 7, 8).

The computation is :func:`planetias.model.stiffness_summary.stiffness_summary` and the figures
come from :mod:`planetias.scenarios.reports.stiffness_figures`; both are imported only when the
command
runs, so the rest of the command line works without them.

Interface expected of those modules:

* ``stiffness_summary(gearset, options, fault, eccentricity) -> dict``: min/max/mean
  stiffness of each mesh [N/m], contact ratios, Fourier-fit error (plain data or numpy).
* ``stiffness_figures(gearset, options, fault, eccentricity) -> {file name: Figure}``: the
  figures, which this command writes into ``--out DIR`` (staged; moved in only when every
  file is complete).
"""

from __future__ import annotations

import argparse
import importlib
from typing import Any

from .output_checks import check_output_dir, scenario_inputs
from .support import CommandFailed, add_command, emit_json, format_mapping, load_from_args

__all__ = ["register"]

MESH_STIFFNESS = "planetias.model.stiffness_summary"
FIGURES = "planetias.scenarios.reports.stiffness_figures"


def register(subparsers: Any) -> None:
    """Add the ``stiffness`` command."""
    parser = add_command(
        subparsers,
        "stiffness",
        run,
        help="time-varying mesh stiffness summary; figures like Figs. 2-4, 7, 8 with --out",
        description="Summarise the time-varying mesh stiffness of the scenario's meshes "
        "(min/max/mean [N/m], contact ratios, Fourier-fit error). With --out DIR, also write "
        "the summary as JSON and the stiffness figures into DIR (atomically).",
    )
    parser.add_argument("--out", metavar="DIR", help="write stiffness_summary.json and figures")


def _import(name: str, needed_for: str) -> Any:
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as error:
        if error.name and name.startswith(error.name):
            raise CommandFailed(f"{needed_for} needs {name}, which is not available") from None
        raise CommandFailed(f"{name} cannot be imported: {error}") from None
    except ImportError as error:
        raise CommandFailed(f"{name} cannot be imported: {error}") from None


def run(args: argparse.Namespace) -> int:
    """Compute and print (and with ``--out`` write) the stiffness summary."""
    from planetias.infrastructure.atomic import atomic_output_dir
    from planetias.infrastructure.progress import step

    if args.out is not None:
        check_output_dir(args.out, scenario_inputs(args))
    scenario = load_from_args(args)
    mesh_stiffness = _import(MESH_STIFFNESS, "planetias stiffness")
    p = scenario.parameters
    with step("computing mesh stiffness", quiet=args.quiet):
        summary = mesh_stiffness.stiffness_summary(
            p.gearset, p.stiffness, p.condition.sun_fault, p.condition.sun_eccentricity
        )
    report = {
        "scenario": scenario.name,
        "source": scenario.source,
        "condition": scenario.condition_label,
        "summary": summary,
    }
    if args.out:
        figures = _import(FIGURES, "planetias stiffness --out")
        from planetias.scenarios.reports.figure_io import save_figure

        draw = getattr(figures, "stiffness_figures", None)
        if draw is None:
            raise CommandFailed(f"{FIGURES} has no stiffness_figures()")
        with (
            step("drawing stiffness figures", quiet=args.quiet),
            atomic_output_dir(args.out) as out,
        ):
            out.write_json("stiffness_summary.json", _plain(report))
            drawn = draw(
                p.gearset, p.stiffness, p.condition.sun_fault, p.condition.sun_eccentricity
            )
            for name, figure in drawn.items():
                save_figure(figure, out.path(name))
        report["written"] = [str(path) for path in out.written]
    if args.json:
        emit_json(report)
    else:
        print(f"mesh stiffness of {scenario.name} ({scenario.condition_label})")
        print(format_mapping(_with_units(summary)))
        for path in report.get("written", []):
            print(f"wrote {path}")
    return 0


# The unit of each number of the summary, by key, for the text output (the JSON keeps SI
# numbers; its keys are documented in model.stiffness_summary.stiffness_summary).
_UNITS = {
    "min": "N/m",
    "max": "N/m",
    "mean": "N/m",
    "single_pair_min": "N/m",
    "single_pair_max": "N/m",
    "contact_ratio": "pairs in contact, mean",
    "approach": "of a base pitch",
    "recess": "of a base pitch",
    "faulty_pair_contact_ratio": "pairs in contact, mean",
    "faulty_pair_approach": "of a base pitch",
    "stiffness_loss": "fraction of the healthy tooth's",
    "mean_loss": "fraction of the healthy tooth's",
    "depth": "of the mean stiffness",
    "phase": "rad",
    "a": "of the mean stiffness",
    "b": "of the mean stiffness",
    "eccentricity": "m",
    "mean_stiffness_per_center_distance": "N/m per m",
    "equivalent_depth": "of the mean stiffness",
}
_FIT_ERROR = "of the peak-to-peak"


def _with_units(summary: dict[str, Any], fit_error: bool = False) -> dict[str, Any]:
    """The summary with each number as text followed by its unit, ``5.98583e+08 N/m``."""
    shown: dict[str, Any] = {}
    for key, value in summary.items():
        if isinstance(value, dict):
            shown[key] = _with_units(value, fit_error=key == "fourier_fit_error")
        elif isinstance(value, float) and (fit_error or key in _UNITS):
            shown[key] = f"{value:.6g} {_FIT_ERROR if fit_error else _UNITS[key]}"
        else:
            shown[key] = value
    return shown


def _plain(report: dict[str, Any]) -> Any:
    from .support import jsonable

    return jsonable(report)
