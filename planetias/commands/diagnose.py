"""``planetias diagnose RECORDING --scenario SCENARIO``: the paper's chain and a verdict.

:func:`planetias.diagnose` does the work: the recording becomes IAS (elapsed-time method, after
the pulse-train check of :func:`~planetias.scenarios.pulses.pulse_pipeline.process_pulses`); the
scenario supplies the gear
set's characteristic orders (abnormal order ``O_as`` = the sun-fault order, ``O_m`` = the mesh
order; Table 2). Then: :func:`~planetias.diagnostics.analyze_abnormal` (order and envelope
spectra, reconstruction, kurtosis, SER: Sections 4.2 and 5), the time-synchronous average over
the sun's revolution relative to the carrier with FM0, FM4, NA4, M6A and M8A,
:func:`~planetias.diagnostics.classify_condition`'s verdict with its reason, and the chain at
each location's abnormal orders (sun ``N Z_r/Z_s``, planet ``Z_r/Z_p``, ring ``N``) with the
gear the evidence points to (``fault_location``). With ``--out DIR``:
``summary.json`` and the figures like the paper's Figs. 9-12.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from planetias.scenarios.pulses.pulse_pipeline import (
    scenario_orders,
)

from .pulse_options import add_pulse_options, check_pulse_inputs, say_report
from .support import add_command, add_overrides_option, emit_json, jsonable, load_from_args

__all__ = ["FIGURES", "register"]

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


def diagnose_command(args) -> int:
    """Read, check, analyse, classify (:func:`planetias.diagnose`); print and write."""
    import planetias
    from planetias.infrastructure.progress import step

    from .output_checks import check_output_dir, scenario_inputs

    if args.out is not None:  # checked before any work; '' refused
        check_output_dir(args.out, scenario_inputs(args))
    check_pulse_inputs(args)
    scenario = load_from_args(args)
    diagnosis = planetias.diagnose(
        args.recording,
        scenario,
        ppr=args.ppr,
        channel=args.channel,
        clock_hz=args.clock_hz,
        repair=args.repair,
        remove_line_error=args.remove_line_error,
        encoder=args.encoder,
        quiet=args.quiet,
    )
    processed = diagnosis.processed
    result = diagnosis.to_dict()
    say_report(processed, args.quiet)
    for note in result["notes"]:
        print(f"planetias: note: {processed.recording.source}: {note}", file=sys.stderr)
    for caveat in result["caveats"][len(processed.warnings) :]:
        print(f"planetias: warning: {processed.recording.source}: {caveat}", file=sys.stderr)
    if args.out:
        from planetias.infrastructure.atomic import atomic_output_dir

        with (
            step("drawing the figures", quiet=args.quiet),
            atomic_output_dir(args.out) as out,
        ):
            out.write_json("summary.json", jsonable(result))
            _figures(out, processed, diagnosis.carrier, scenario)
        result = {**result, "written": [str(p) for p in out.written]}
    if args.json:
        emit_json(result)
    else:
        _print_text(result)
    return 0


def _figures(out, processed, diagnosis, scenario) -> None:
    from planetias.scenarios.reports.diagnostics_figures import (
        envelope_figure,
        ias_waveform_figure,
        order_spectrum_figure,
        reconstruction_figure,
    )
    from planetias.scenarios.reports.figure_io import save_figure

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
    where = result.get("fault_location")
    if where is not None:
        others = [w for w in result["fault_locations"] if w != where]
        print(f"fault location: {where}" + (f" (also {', '.join(others)})" if others else ""))
    for name, item in result.get("locations", {}).items():
        sers = ", ".join("n/a" if s is None else f"{s:.3g}" for s in item["ser"])
        state = "impulsive" if item["impulsive"] else "present" if item["present"] else "absent"
        share = item.get("exclusive_share")
        own = "" if share is None else f", {share:.0%} off the sun's lines"
        print(
            f"  {name:6s} order {item['abnormal_order']:.6g}: kurtosis "
            f"{item['kurtosis_reconstructed']:.3g}, {item['relative_rms']:.2g} of the rms, "
            f"SER {sers} ({state}{own})"
        )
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
