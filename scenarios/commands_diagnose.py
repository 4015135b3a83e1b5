"""``planetias diagnose RECORDING --scenario SCENARIO``: the paper's chain and a verdict.

The recording becomes IAS (elapsed-time method, after the pulse-train check of
:func:`~planetias.scenarios.commands_recording.process_pulses`); the scenario supplies the gear
set's characteristic orders (abnormal order ``O_as`` = the sun-fault order, ``O_m`` = the mesh
order; Table 2). Then: :func:`~planetias.diagnostics.analyze_abnormal` (order and envelope
spectra, reconstruction, kurtosis, SER: Sections 4.2 and 5), the time-synchronous average over
the sun's revolution relative to the carrier with FM0, FM4, NA4, M6A and M8A, and
:func:`~planetias.diagnostics.classify_condition`'s verdict with its reason. With ``--out DIR``:
``summary.json`` and the figures like the paper's Figs. 9-12.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from .command_support import add_command, add_overrides_option, emit_json, jsonable, load_from_args
from .commands_recording import add_pulse_options, say_report
from .pulse_pipeline import (
    gear_protected_orders,
    minimum_pulses,
    process_pulses,
    read_with_ppr,
    scenario_orders,
)
from .recording_checks import check_metadata, check_orders

__all__ = ["diagnose_ias", "register"]

#: Relative difference of the recording's mean speed from the scenario's that earns a warning.
SPEED_TOLERANCE = 0.05

FIGURES = {
    "ias_waveform.png": "Fig. 9",
    "order_spectrum.png": "Fig. 10",
    "envelope_spectrum.png": "Fig. 11",
    "reconstruction.png": "Fig. 12",
}


def register(subparsers: Any) -> None:
    """Add the ``diagnose`` command."""
    parser = add_command(
        subparsers,
        "diagnose",
        diagnose_command,
        scenario=False,
        help="diagnose an encoder recording: localized fault, eccentricity, both or healthy",
        description="Read RECORDING, check its pulse train, compute the carrier IAS, and run "
        "the paper's chain with the gear orders of SCENARIO: order and envelope spectra, "
        "abnormal-preserving reconstruction, kurtosis (Table 3), SER (Table 4), the TSA "
        "indicators FM0, FM4, NA4, M6A, M8A, and a verdict with its reason. With --out DIR, "
        "write DIR/summary.json and figures like Figs. 9-12.",
    )
    parser.add_argument("recording", metavar="RECORDING", help="encoder recording to read")
    parser.add_argument(
        "--scenario",
        metavar="SCENARIO",
        required=True,
        help="scenario file or shipped name (its gear set gives the orders)",
    )
    add_overrides_option(parser)
    add_pulse_options(parser)
    parser.add_argument("--out", metavar="DIR", help="write summary.json and figures here")


def diagnose_ias(speed, ppr: int, orders, *, uncorrected=None):
    """:func:`~planetias.diagnostics.diagnose_carrier_ias` with a gear set's orders."""
    from planetias.diagnostics import diagnose_carrier_ias

    return diagnose_carrier_ias(
        speed, ppr, orders.sun_fault, orders.mesh, orders.sun_relative, uncorrected=uncorrected
    )


def _finite(value):
    return None if value is None or not math.isfinite(value) else float(value)


def diagnose_command(args) -> int:
    """Read, check, analyse, classify; print and optionally write the results."""
    from .command_support import check_output_dir, scenario_inputs
    from .progress import step

    if args.out is not None:  # checked before any work; '' refused
        check_output_dir(args.out, scenario_inputs(args))
    scenario = load_from_args(args)
    orders = scenario_orders(scenario)
    recording, ppr = read_with_ppr(args.recording, args.ppr, scenario.encoder.ppr, args.channel)
    notes = check_metadata(recording, scenario)
    need, why = minimum_pulses(orders, ppr)
    with step("checking the pulse train", quiet=args.quiet):
        processed = process_pulses(
            recording,
            ppr,
            repair=args.repair,
            remove_line_error=args.remove_line_error,
            protect_orders=gear_protected_orders(scenario, ppr) if args.remove_line_error else (),
            min_pulses=need,
            min_pulses_reason=why,
            encoder=args.encoder,
        )
    say_report(processed, args.quiet)
    for note in notes:
        print(f"planetias: note: {recording.source}: {note}", file=sys.stderr)
    with step("analysing the IAS", quiet=args.quiet):
        diagnosis = diagnose_ias(
            processed.ias.speed, ppr, orders, uncorrected=processed.uncorrected_speed()
        )
        check = None
        g = scenario.gearset
        if processed.ias.speed.size / ppr * g.ring_teeth / g.sun_teeth >= 4.0:
            check = check_orders(processed.ias.speed, scenario, ppr)
    result = _summary(scenario, processed, diagnosis)
    result["gear_orders_check"] = None if check is None else jsonable(check)
    if check is not None and check.consistent is False:
        # the chain's numbers stand; the verdict does not: the orders it read are another
        # gear set's
        result["verdict_withheld"] = result["verdict"]
        result["verdict"] = "inconclusive"
        result["verdict_reason"] = f"the recording does not match the scenario: {check.reason}"
    for caveat in result["caveats"][len(processed.warnings) :]:
        print(f"planetias: warning: {recording.source}: {caveat}", file=sys.stderr)
    if args.out:
        from .atomic import atomic_output_dir

        with (
            step("drawing the figures", quiet=args.quiet),
            atomic_output_dir(args.out) as out,
        ):
            out.write_json("summary.json", jsonable(result))
            _figures(out, processed, diagnosis, scenario)
        result["written"] = [str(p) for p in out.written]
    if args.json:
        emit_json(result)
    else:
        _print_text(result)
    return 0


def _summary(scenario, processed, diagnosis) -> dict:
    a, v = diagnosis.analysis, diagnosis.verdict
    ias, ppr = processed.ias, processed.ppr
    mean_speed = float(ias.speed.mean())
    g = scenario.gearset
    expected = scenario.parameters.operating.input_speed / (1.0 + g.ring_teeth / g.sun_teeth)
    caveats = list(processed.warnings)
    if abs(mean_speed / expected - 1) > SPEED_TOLERANCE:
        off = 100 * (mean_speed / expected - 1)
        caveats.append(
            f"mean carrier speed {mean_speed:.4g} rad/s is {off:+.1f} % off the scenario's "
            f"{expected:.4g} rad/s (another operating point, or ppr={ppr} wrong: "
            f"ppr={ppr * mean_speed / expected:.0f} would match)"
        )
    return {
        "recording": processed.recording.source,
        "scenario": scenario.name,
        "ppr": ppr,
        "pulses": processed.recording.n_pulses,
        "samples_used": diagnosis.n_used,
        "revolutions_used": diagnosis.n_used / ppr,
        "mean_speed_rad_per_s": mean_speed,
        "scenario_carrier_speed_rad_per_s": expected,
        "abnormal_order": diagnosis.abnormal_order,
        "mesh_order": diagnosis.mesh_order,
        "kurtosis_raw": float(a.kurtosis_raw),
        "kurtosis_reconstructed": float(a.kurtosis_reconstructed),
        "ser": [_finite(float(s)) for s in a.ser.values],
        "ser_harmonics": list(a.ser.harmonics),
        "ser_sidebands_per_side": a.ser.n_sidebands,
        "reconstruction_method": a.reconstruction.method,
        "indicators": diagnosis.indicators,
        "verdict": v.label,
        "verdict_reason": v.reason,
        "verdict_evidence": jsonable(v.evidence),
        "caveats": caveats,
        "pulse_report": processed.report_dict(),
    }


def _figures(out, processed, diagnosis, scenario) -> None:
    from .diagnostics_figures import (
        envelope_figure,
        ias_waveform_figure,
        order_spectrum_figure,
        reconstruction_figure,
    )
    from .figure_io import save_figure

    a, n = diagnosis.analysis, diagnosis.n_used
    o = scenario_orders(scenario)
    title = f"{processed.recording.source} ({scenario.name} orders): {diagnosis.verdict.label}"
    angle = processed.ias.angle[:n]
    waveform = ias_waveform_figure(
        [(title, angle, processed.ias.speed[:n])],
        revolutions=5,
        abnormal_period=2 * math.pi / o.sun_fault,
    )
    save_figure(waveform, out.path("ias_waveform.png"))
    save_figure(order_spectrum_figure([(title, a.spectrum)], o), out.path("order_spectrum.png"))
    save_figure(
        envelope_figure([(title, a.envelope_spectrum)], o), out.path("envelope_spectrum.png")
    )
    rebuilt = reconstruction_figure([(title, angle, a.reconstruction.signal)], revolutions=5)
    save_figure(rebuilt, out.path("reconstruction.png"))


def _print_text(result: dict) -> None:
    ser = ", ".join("n/a" if s is None else f"{s:.3g}" for s in result["ser"])
    ind = result["indicators"]
    shown = ", ".join(
        f"{k.upper()} {'n/a' if ind[k] is None else f'{ind[k]:.3g}'}"
        for k in ("fm0", "fm4", "na4", "m6a", "m8a")
    )
    print(f"verdict: {result['verdict']}")
    print(f"  {result['verdict_reason']}")
    print(
        f"kurtosis raw {result['kurtosis_raw']:.3g}, reconstructed "
        f"{result['kurtosis_reconstructed']:.3g}; SER at 1x-3x mesh: {ser}"
    )
    print(f"TSA indicators: {shown}")
    print(
        f"{result['samples_used']} samples ({result['revolutions_used']:g} carrier revolutions) "
        f"at ppr={result['ppr']}, abnormal order {result['abnormal_order']:g}, mesh order "
        f"{result['mesh_order']:g}"
    )
    for path in result.get("written", []):
        print(f"wrote {path}")
