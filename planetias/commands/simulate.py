"""``planetias run`` and ``planetias modes``: simulate a scenario, and its natural modes."""

from __future__ import annotations

import sys

from .output_checks import check_output_dir, scenario_inputs
from .support import CommandFailed, add_command, emit_json, format_mapping, load_from_args


def register(subparsers) -> None:
    """Add the ``run`` and ``modes`` commands."""
    parser = add_command(
        subparsers,
        "run",
        run_command,
        help="simulate the carrier IAS from the periodic steady state",
        description="Simulate SCENARIO at encoder resolution from its periodic steady state and "
        "write DIR/summary.json, DIR/ias.npz and DIR/carrier_ias.png.",
    )
    parser.add_argument("--out", metavar="DIR", required=True, help="output folder")
    parser.add_argument(
        "--no-floquet",
        action="store_true",
        help="find the orbit by forward shooting only (faster; no full Floquet spectrum)",
    )
    add_command(
        subparsers,
        "modes",
        modes_command,
        help="natural frequencies, mode shapes and Floquet stability",
        description="Modal analysis of SCENARIO's linearized model at the mean mesh stiffness, "
        "and the largest Floquet multiplier of its periodic orbit.",
    )


def _simulate(scenario, quiet: bool, floquet: bool = True):
    from planetias.model.simulation import SimulationError, UnstableOrbitError
    from planetias.scenarios.reports.simulation_report import simulate_scenario

    try:
        return simulate_scenario(scenario, quiet=quiet, floquet=floquet)
    except UnstableOrbitError as error:
        raise CommandFailed(str(error)) from None
    except SimulationError as error:
        raise CommandFailed(str(error)) from None


def run_command(args) -> int:
    """Simulate and write the results atomically."""
    from planetias.infrastructure.atomic import atomic_output_dir
    from planetias.scenarios.reports.figure_io import save_figure
    from planetias.scenarios.reports.simulation_report import (
        carrier_ias_figure,
        ias_arrays,
        summary,
    )

    check_output_dir(args.out, scenario_inputs(args))
    scenario = load_from_args(args)
    result = _simulate(scenario, args.quiet, floquet=not args.no_floquet)
    report = summary(result)
    with atomic_output_dir(args.out) as out:
        out.write_json("summary.json", report)
        out.write_bytes("ias.npz", ias_arrays(result))
        save_figure(carrier_ias_figure(result), out.path("carrier_ias.png"))
    for event in report["contact_loss"]:
        print(
            f"planetias: warning: contact loss in the {event['mesh']} mesh of planet "
            f"{event['planet']} from carrier angle {event['carrier_angle_rad']:.4f} rad "
            f"(min force {event['min_force_N']:.1f} N); a linear mesh spring cannot represent it",
            file=sys.stderr,
        )
    if args.json:
        emit_json(report)
    elif not args.quiet:
        keys = (
            "scenario",
            "condition",
            "torque_balance",
            "floquet_max_abs",
            "carrier_ias_peak_to_peak_rad_per_s",
            "kurtosis_raw",
            "kurtosis_reconstructed",
            "ser",
        )
        print(format_mapping({k: report[k] for k in keys if k in report}))
        print(f"wrote {', '.join(str(p) for p in out.written)}")
    return 0


def modes_command(args) -> int:
    """Natural frequencies and the largest Floquet multiplier (exit 1 when unstable)."""
    import numpy as np

    from planetias.model.modes import modal_analysis
    from planetias.model.simulation import SimulationError, UnstableOrbitError
    from planetias.scenarios.reports.simulation_report import build_model

    scenario = load_from_args(args)
    model, simulator = build_model(scenario)
    modes = modal_analysis(model)
    try:
        simulator.check_flutter()
        orbit = simulator.floquet_multipliers()
        floquet, stable, method = orbit.max_multiplier, orbit.stable, orbit.method
    except UnstableOrbitError as error:  # grows by more than e^30 a period: not integrated
        floquet, stable, method = float(np.max(np.abs(error.multipliers))), False, "estimate"
    except SimulationError as error:
        raise CommandFailed(str(error)) from None
    report = {
        "scenario": scenario.name,
        "torque_balance": model.balance.name,
        "dofs": list(modes.dofs),
        "natural_frequencies_hz": [float(f) for f in modes.natural_frequencies_hz],
        "flutter": modes.flutter,
        "damped_growth_rate_per_s": modes.damped_growth_rate,
        "floquet_max_abs": floquet,
        "floquet_method": method,
        "stable": stable,
        "mode_shapes": [[float(v.real) for v in column] for column in modes.mode_shapes.T],
    }
    if args.json:
        emit_json(report)
    else:
        print(format_mapping({k: v for k, v in report.items() if k != "mode_shapes"}))
    if not stable:
        print(
            f"planetias: error: the periodic orbit is unstable (|mu| = {floquet:.3g}"
            f"{', flutter at the mean stiffness' if modes.flutter else ''})",
            file=sys.stderr,
        )
    return 0 if stable else 1
