"""``planetias identify RECORDING --scenario SCENARIO``: fit the model, select the condition.

The recording becomes the carrier IAS after the pulse-train check of
:func:`~planetias.commands.record.process_pulses`; the scenario supplies the gear
set, shafts, damping and operating point (its ``condition`` section is ignored: every fit
starts healthy and the recording decides). :class:`~planetias.estimation.Identifier` fits the
healthy, localized-fault, eccentricity and both models and selects one by BIC; the estimates
come with standard deviations, 95 % intervals, correlations and plain words where the carrier
IAS cannot tell. With ``--out DIR``: ``identification.json`` and the figures ``fit.png``,
``residual.png`` and ``estimates.png`` (``quality.png`` for a refused recording).

Before any fit the recording is checked against the scenario: tooth counts in its own
metadata, and its sharp lines against the scenario's comb of gear orders
(:mod:`planetias.scenarios.recordings.recording_checks`). After the fits, the best candidate's
residual is tested against
the recording's noise: when even it does not explain the recording the verdict is
``inconclusive`` (exit 0), with what to check, and its numbers are its last iterate.

Exit codes: 0 identified or inconclusive; 2 bad input (the recording too short or too noisy
to identify anything, with the figures behind it; a recording of another gear set); 1 the
selected candidate's own fit did not converge (its last iterate is printed; nothing from it
is reported as an estimate).
"""

from __future__ import annotations

import sys
from typing import Any

from .identify_report import say_identification, write_not_converged, write_refusal
from .pulse_options import add_pulse_options, check_pulse_inputs, say_report
from .support import CommandFailed, add_command, add_overrides_option, emit_json, load_from_args

__all__ = ["register"]

#: The candidates the identification fits (the progress counts them).
CANDIDATES = ("healthy", "localized fault", "eccentricity", "both")


def register(subparsers: Any) -> None:
    """Add the ``identify`` command."""
    parser = add_command(
        subparsers,
        "identify",
        identify_command,
        scenario=False,
        help="identify the gearbox's condition from an encoder recording (model fit)",
        description="Read RECORDING, check its pulse train, and fit the model of SCENARIO's "
        "gear set to the carrier IAS by Gauss-Newton: healthy, localized fault, eccentricity "
        "and both, selected by BIC. Prints the tooth stiffness loss, the eccentricity (Eq. "
        "14's depth, or the sun's offset [um] for a transmission-error model) and its phase, "
        "the faulty tooth, each with its standard deviation and 95 % interval, and the "
        "evidence. The scenario's condition is ignored but for its eccentricity model. With "
        "--out DIR, write identification.json and figures.",
    )
    parser.add_argument("recording", metavar="RECORDING", help="encoder recording to read")
    parser.add_argument(
        "--scenario",
        metavar="SCENARIO",
        required=True,
        help="scenario file or shipped name: the gear set and operating point",
    )
    add_overrides_option(parser)
    add_pulse_options(
        parser,
        line_error_note="; the period average the periodic fit reads holds only the gear "
        "orders, where the pattern stays: it changes the noise the fit weighs (the pattern's "
        "scatter away from them goes) and the record multiple shooting fits; a calibration "
        "(--encoder) removes the pattern at the gear orders too",
    )
    parser.add_argument("--out", metavar="DIR", help="write identification.json and figures")
    parser.add_argument(
        "--first-line",
        type=int,
        metavar="K",
        help="encoder line of the first pulse (default: the recording's metadata "
        "'first_pulse_line', else 1; a wrong value is absorbed by the encoder offset within "
        "half a mesh cycle)",
    )
    parser.add_argument(
        "--mode",
        choices=("periodic", "multiple_shooting"),
        help="periodic (default, fast: the period average against the periodic orbit) or "
        "multiple_shooting (the whole record, for transients; minutes)",
    )
    parser.add_argument(
        "--criterion",
        choices=("bic", "aic"),
        help="information criterion of the verdict (default bic)",
    )
    parser.add_argument(
        "--nuisance",
        metavar="LIST",
        help="comma-separated nuisance unknowns (default input_speed,load_torque,"
        "mesh_damping_ratio,mesh_stiffness_factor,encoder_offset; also ias_offset)",
    )
    parser.add_argument(
        "--fault-gears",
        metavar="LIST",
        help="comma-separated gears whose tooth faults are candidates (default sun,ring,planet;"
        " sun always; a planet's fault beside an eccentricity is fitted over 7.75 turns: "
        "minutes on a translational model)",
    )
    parser.add_argument(
        "--max-iterations",
        type=int,
        metavar="N",
        help="iterations allowed per fit (default: planetias.estimation's IdentificationSettings)",
    )
    parser.add_argument(
        "--eccentricity-model",
        choices=("modulation", "transmission_error"),
        default=None,
        help="Eq. 14's stiffness modulation (depth) or the sun offset's transmission error "
        "[um] (default: the scenario's eccentricity model, else transmission_error for "
        "translational_torsional dofs, modulation for the torsional balances)",
    )


def identify_command(args) -> int:
    """Read, check, identify (:func:`planetias.api.prepare_identification`,
    :func:`planetias.api.fit_prepared`); print and write the result."""
    from .output_checks import check_output_dir, scenario_inputs

    check_pulse_inputs(args)  # before the estimation room is even imported (a second of CPU)
    if args.out is not None:  # every option checked before any work; '' refused
        check_output_dir(args.out, scenario_inputs(args))
    from planetias.api import fit_prepared, prepare_identification
    from planetias.estimation import ConvergenceError, Identifier, RecordingError
    from planetias.identification import tuned_uncertainty
    from planetias.infrastructure.progress import Progress, step
    from planetias.model.simulation import SimulationError

    settings = _settings_from(args)
    scenario = load_from_args(args)
    prepared = prepare_identification(
        args.recording,
        scenario,
        ppr=args.ppr,
        channel=args.channel,
        clock_hz=args.clock_hz,
        repair=args.repair,
        remove_line_error=args.remove_line_error,
        encoder=args.encoder,
        first_line=args.first_line,
    )
    source = prepared.measured.source
    say_report(prepared.processed, args.quiet or args.json)
    for note in prepared.notes:
        print(f"planetias: note: {source}: {note}", file=sys.stderr)
    with step("building the model", quiet=args.quiet):
        try:
            identifier = Identifier(
                scenario.parameters,
                scenario.simulation,
                prepared.ppr,
                settings,
                baseline=tuned_uncertainty(scenario),
            )
        except SimulationError as error:
            raise CommandFailed(str(error)) from None
    candidates = CANDIDATES
    with Progress(len(candidates), "identifying", quiet=args.quiet) as bar:

        def progress(stage, iteration, cost):
            name = stage.removesuffix(" (shooting)")
            position = candidates.index(name) + 1 if name in candidates else bar.count
            bar.label = f"identifying {name} (iteration {iteration}), candidate"
            bar.update(max(position - bar.count, 0))

        try:
            fit = fit_prepared(prepared, identifier, progress=progress)
        except RecordingError as error:
            write_refusal(args, error, prepared.measured, identifier.lines)
            raise
        except ConvergenceError as error:
            write_not_converged(args, error)
        except SimulationError as error:
            raise CommandFailed(str(error)) from None
    doc = fit.to_dict()
    failed = document = None
    if args.out:
        from planetias.infrastructure.atomic import atomic_output_dir
        from planetias.scenarios.reports.figure_io import save_figure
        from planetias.scenarios.reports.identify_figures import estimates_figure, residual_figure

        figures = (
            ("fit.png", fit.plot),
            ("residual.png", lambda: residual_figure(fit.result, prepared.ppr)),
            ("estimates.png", lambda: estimates_figure(fit.result)),
        )
        with (
            step("writing the figures", quiet=args.quiet),
            atomic_output_dir(args.out) as out,
        ):
            document = out.write_json("identification.json", doc)
            for name, draw in figures:
                try:  # a figure that cannot be drawn does not take the identification with it
                    save_figure(draw(), out.path(name))
                except Exception as error:  # reported below, exit status 1
                    failed = failed or f"{name}: {type(error).__name__}: {error}"
        if not args.quiet and not args.json:
            print(f"wrote {', '.join(str(p) for p in out.written)}", file=sys.stderr)
    if args.json:
        emit_json(doc)
    else:
        say_identification(doc)
    if failed is not None:
        raise CommandFailed(
            f"the identification is written ({document}), but a figure could not be drawn "
            f"({failed}); please report it"
        )
    return 0


def _settings_from(args):
    """The identification settings the options give, validated as the API's keywords are
    (a bad value named by its option); the rest the settings' defaults."""
    from planetias.api import identification_settings

    from .support import UsageError

    nuisance = None
    if args.nuisance is not None:
        nuisance = [n.strip() for n in args.nuisance.split(",") if n.strip()]
        if not nuisance:
            raise UsageError(f"--nuisance {args.nuisance!r}: give comma-separated unknowns")
    gears = None
    if getattr(args, "fault_gears", None) is not None:
        gears = [g.strip() for g in args.fault_gears.split(",") if g.strip()]
        if not gears:
            raise UsageError(f"--fault-gears {args.fault_gears!r}: give comma-separated gears")
    if args.first_line is not None and args.first_line < 0:
        raise UsageError(f"--first-line {args.first_line} must be a line index >= 0")
    given = {
        "mode": args.mode,
        "criterion": args.criterion,
        "nuisance": nuisance,
        "fault_gears": gears,
        "max_iterations": args.max_iterations,
        "eccentricity_model": args.eccentricity_model,
    }
    given = {k: v for k, v in given.items() if v is not None}
    try:
        settings = identification_settings(**given)
    except ValueError as error:
        named = [k for k in given if str(error).startswith((f"{k}=", f"{k} "))]
        if not named:
            raise
        option = f"--{named[0].replace('_', '-')} {getattr(args, named[0])}"
        raise UsageError(f"{option}: {error}") from None
    return settings
