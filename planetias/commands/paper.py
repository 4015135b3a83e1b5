"""``planetias paper``: the paper's Sections 4-5 on the shipped scenarios, end to end."""

from __future__ import annotations

import math
import sys
import time

from .output_checks import check_output_dir
from .support import CommandFailed, UsageError, add_command, add_overrides_option, emit_json


def register(subparsers) -> None:
    """Add the ``paper`` command."""
    parser = add_command(
        subparsers,
        "paper",
        paper_command,
        scenario=False,
        help="recompute the paper's Tables 2-4 and Figs. 2-4, 7-12 on the shipped scenarios",
        description="Simulate the four conditions of scenarios/paper/ (healthy, sun fault, sun "
        "eccentricity, both), analyse the carrier IAS as the paper does and write DIR/report.md "
        "with Tables 2-4 beside the paper's values, DIR/summary.json and the figures.",
    )
    parser.add_argument("--out", metavar="DIR", required=True, help="output folder")
    add_overrides_option(
        parser,
        help="override a key in all four scenarios, e.g. --set model.torque_balance=classical "
        "(not condition.*: the four conditions are what the paper compares)",
    )


def _cases(overrides, quiet):
    from planetias.model.simulation import SimulationError
    from planetias.scenarios.loader import load_scenario
    from planetias.scenarios.reports.paper_report import CONDITIONS, PaperCase
    from planetias.scenarios.reports.simulation_report import ias_analysis, simulate_scenario

    scenarios = {name: load_scenario(f"paper/{name}", overrides=overrides) for name in CONDITIONS}
    cases = {}
    for i, (name, scenario) in enumerate(scenarios.items()):  # all validated before the runs
        label = f"condition {i + 1}/{len(scenarios)}, {scenario.name}"
        try:
            run = simulate_scenario(scenario, quiet=quiet, label=label)
        except SimulationError as error:
            raise CommandFailed(f"paper/{name}: {error}") from None
        cases[name] = PaperCase(name, run, ias_analysis(run))
    return cases


def _figures(cases, out) -> list[str]:
    """Figs. 2-4, 7-8 (stiffness) and 9-12 (IAS), as paths relative to the report."""
    from planetias.model.orders import characteristic_orders
    from planetias.scenarios.reports import diagnostics_figures as figs
    from planetias.scenarios.reports.figure_io import save_figure
    from planetias.scenarios.reports.paper_report import TITLES
    from planetias.scenarios.reports.stiffness_figures import stiffness_figures

    fault_case = cases["sun_fault_eccentricity"].run.scenario.parameters
    drawn = stiffness_figures(
        fault_case.gearset,
        fault_case.stiffness,
        fault_case.condition.sun_fault,
        fault_case.condition.sun_eccentricity,
    )
    g = next(iter(cases.values())).run.scenario.parameters.gearset
    orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
    panels_ias = [
        (TITLES[n], c.run.solution.carrier_angle, c.run.solution.carrier_ias_fluctuation)
        for n, c in cases.items()
    ]
    spectra = [(TITLES[n], c.analysis.spectrum) for n, c in cases.items()]
    envelopes = [(TITLES[n], c.analysis.envelope_spectrum) for n, c in cases.items()]
    rebuilt = [
        (TITLES[n], c.run.solution.carrier_angle, c.analysis.reconstruction.signal)
        for n, c in cases.items()
    ]
    one_period = 2 * math.pi / orders.sun_fault
    drawn["fig09_ias.png"] = figs.ias_waveform_figure(
        panels_ias, revolutions=5, abnormal_period=one_period
    )
    drawn["fig10_order_spectra.png"] = figs.order_spectrum_figure(spectra, orders)
    drawn["fig11_envelope_spectra.png"] = figs.envelope_figure(envelopes, orders)
    drawn["fig12_reconstructed.png"] = figs.reconstruction_figure(rebuilt)
    for name, figure in drawn.items():
        save_figure(figure, out.path(f"figures/{name}"))
    return [f"figures/{name}" for name in drawn]


def _refuse_condition_overrides(overrides) -> None:
    """``--set condition.*`` would put one condition into all four cases, labelled as four."""
    for text in overrides:
        key = text.partition("=")[0].strip()
        if key == "condition" or key.startswith("condition."):
            raise UsageError(
                f"paper --set {text}: the four cases are the paper's four conditions (healthy, "
                "sun fault, sun eccentricity, both), so a condition cannot be set for all of "
                "them; change one case with e.g. 'planetias run paper/sun_fault --set "
                f"{text} --out DIR'"
            )


def paper_command(args) -> int:
    """Run the four conditions and write the report."""
    from planetias.infrastructure.atomic import atomic_output_dir
    from planetias.model.orders import characteristic_orders
    from planetias.scenarios.reports.paper_report import markdown_report, pattern_checks

    start = time.perf_counter()
    check_output_dir(args.out)
    _refuse_condition_overrides(args.overrides)
    cases = _cases(args.overrides, args.quiet)
    g = cases["healthy"].run.scenario.parameters.gearset
    orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
    entries = {name: case.entry() for name, case in cases.items()}
    balance = cases["healthy"].run.model.balance.name
    notes = (
        f"Torque balance: `{balance}`. Overrides: "
        + (", ".join(f"`{o}`" for o in args.overrides) if args.overrides else "none")
        + "."
    )
    with atomic_output_dir(args.out) as out:
        figures = _figures(cases, out)
        summary = {
            **entries,
            "orders": {"carrier": orders.to_dict("carrier"), "sun": orders.to_dict("sun")},
            "pattern": pattern_checks(entries),
            "torque_balance": balance,
            "overrides": list(args.overrides),
            "seconds": time.perf_counter() - start,
        }
        out.write_json("summary.json", summary)
        out.write_text("report.md", markdown_report(cases, orders, figures, notes))
    if args.json:
        emit_json(summary)
    elif not args.quiet:
        for name, entry in entries.items():
            ser = ", ".join("n/a" if v is None else f"{v:.3f}" for v in entry["ser"])
            print(
                f"{name:24s} kurtosis raw {entry['kurtosis_raw']:.2f} reconstructed "
                f"{entry['kurtosis_reconstructed']:.2f}  SER {ser}"
            )
        verdict = "holds" if summary["pattern"]["all_hold"] else "does NOT hold"
        print(f"the paper's pattern {verdict}; report: {args.out}/report.md")
    if not summary["pattern"]["all_hold"]:
        print("planetias: warning: the paper's qualitative pattern does not hold", file=sys.stderr)
    return 0
