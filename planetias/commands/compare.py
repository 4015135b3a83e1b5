"""``planetias compare``: one scenario under each torque balance, side by side."""

from __future__ import annotations

from .output_checks import check_output_dir, scenario_inputs
from .support import UsageError, add_command, emit_json, load_from_args

VARIANTS = ("paper", "classical", "pin_compliant")
# beside the torque balances: Lin and Parker's translational-torsional model (model.dofs)
CHOICES = (*VARIANTS, "translational_torsional")


def register(subparsers) -> None:
    """Add the ``compare`` command."""
    parser = add_command(
        subparsers,
        "compare",
        compare_command,
        help="the same scenario under the paper, classical and pin_compliant torque balances",
        description="Natural frequencies, Floquet stability, static torque balance (input, "
        "output, ring), mean mesh forces, the carrier tangential force, the carrier IAS and its "
        "order spectrum, reconstructed kurtosis and SER for each torque balance; optionally a "
        "pin-stiffness sweep showing pin_compliant approach classical.",
    )
    parser.add_argument("--out", metavar="DIR", required=True, help="output folder")
    parser.add_argument(
        "--variants",
        default=",".join(VARIANTS),
        help="comma-separated torque balances, or translational_torsional for the "
        "Lin-Parker model (default: the three torque balances)",
    )
    parser.add_argument(
        "--sweep",
        metavar="KEY=V1,V2,...",
        help="e.g. model.planet_pin_stiffness_N_per_m=1e8,1e9,1e10,1e11",
    )


def _parse_sweep(text: str):
    import math

    from planetias.scenarios.errors import ScenarioError
    from planetias.scenarios.schema import Key
    from planetias.scenarios.validation import lookup

    if "=" not in text:
        raise UsageError(f"--sweep {text!r} is not KEY=V1,V2,...")
    key, values = text.split("=", 1)
    key = key.strip()
    try:
        target = lookup(key, source="--sweep")
    except ScenarioError as error:
        raise UsageError(str(error)) from None
    if not isinstance(target, Key) or target.kind not in ("float", "stiffness", "int"):
        raise UsageError(f"--sweep {key}: not a numeric key of the scenario")
    try:
        numbers = [float(v) for v in values.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"--sweep values {values!r} are not numbers") from None
    if len(numbers) < 2 or any(not (math.isfinite(v) and v > 0) for v in numbers):
        raise UsageError(f"--sweep needs at least two positive values, got {values!r}")
    return key, numbers


def _check_sweep(scenario, key: str, values) -> None:
    """Load the scenario at every sweep value (schema ranges, meshing) before computing."""
    for value in values:
        scenario.with_overrides(["model.torque_balance=pin_compliant", f"{key}={value!r}"])


def _table(results) -> str:
    head = (
        "| variant | stable | max Floquet | lowest modes [Hz] | input / output / ring [N m] "
        "| residual [N m] | carrier force per planet [N] | kurtosis raw / rec. | SER 1x-3x |"
    )
    lines = [head, "|" + "---|" * 9]
    for r in results:
        s = r.statics
        modes = ", ".join(f"{f:.0f}" for f in r.natural_frequencies_hz[:4])
        ind = r.indicators or {}
        ser = ", ".join("n/a" if v is None else f"{v:.3f}" for v in ind.get("ser", []))
        kurt = f"{ind['kurtosis_raw']:.2f} / {ind['kurtosis_reconstructed']:.2f}" if ind else "-"
        floquet = "-" if r.floquet_max_abs is None else f"{r.floquet_max_abs:.3g}"
        lines.append(
            f"| {r.variant} | {'yes' if r.stable else '**no**'} | {floquet} | {modes} | "
            f"{s['input_Nm']:.2f} / {s['output_Nm']:.2f} / {s['ring_Nm']:.2f} | "
            f"{s['residual_Nm']:.3f} | {s['carrier_tangential_force_N'][0]:.1f} | {kurt} | "
            f"{ser or '-'} |"
        )
    return "\n".join(lines)


def compare_command(args) -> int:
    """Run every requested torque balance and write table, figures and JSON."""
    from planetias.infrastructure.atomic import atomic_output_dir
    from planetias.model.orders import characteristic_orders
    from planetias.scenarios.reports.figure_io import save_figure
    from planetias.scenarios.reports.torque_balance_comparison import (
        compare_variants,
        comparison_figure,
        pin_stiffness_sweep,
        sweep_figure,
    )

    check_output_dir(args.out, scenario_inputs(args))
    variants = [v.strip() for v in args.variants.split(",") if v.strip()]
    unknown = [v for v in variants if v not in CHOICES]
    if unknown or not variants:
        raise UsageError(f"--variants {args.variants!r}: choose from {', '.join(CHOICES)}")
    sweep_spec = _parse_sweep(args.sweep) if args.sweep is not None else None
    scenario = load_from_args(args)
    if sweep_spec:
        _check_sweep(scenario, *sweep_spec)
    results = compare_variants(scenario, variants, quiet=args.quiet)
    g = scenario.parameters.gearset
    orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
    report = {"scenario": scenario.name, "variants": [r.as_dict() for r in results]}
    table = _table(results)
    with atomic_output_dir(args.out) as out:
        figure = comparison_figure(results, orders, scenario.simulation.samples_per_revolution)
        save_figure(figure, out.path("torque_balances.png"))
        if sweep_spec:
            report["sweep"] = pin_stiffness_sweep(scenario, *sweep_spec)
            save_figure(sweep_figure(report["sweep"]), out.path("pin_sweep.png"))
        out.write_json("comparison.json", report)
        out.write_text("comparison.md", f"# {scenario.name}: torque balances\n\n{table}\n")
    if args.json:
        emit_json(report)
    elif not args.quiet:
        print(table)
        if sweep_spec:
            for row in report["sweep"]["rows"]:
                print(
                    f"{sweep_spec[0]}={row['value']:.3g}: max |f/f_classical - 1| = "
                    f"{row['max_rel_diff']:.2e}"
                )
        print(f"wrote {', '.join(str(p) for p in out.written)}")
    return 0
