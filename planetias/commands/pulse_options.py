"""The pulse-train options ``ias``, ``diagnose``, ``identify`` and ``encoder-calibrate`` share,
and how their quality report is said on stderr."""

from __future__ import annotations

import sys

from planetias.scenarios.pulses.pulse_pipeline import ProcessedPulses, report_summary

from .support import positive_float, positive_int

__all__ = ["add_clock_option", "add_pulse_options", "check_pulse_inputs", "say_report"]


def check_pulse_inputs(args) -> None:
    """Before any work (and any heavy import): the recording is a regular file of a size that
    can be read, and ``--encoder``'s calibration is one (it is read again where it is used).
    Options that contradict each other are refused before any file is opened."""
    from planetias.scenarios.recordings.input_files import check_input_file

    from .support import UsageError

    if getattr(args, "encoder", None) is not None and getattr(args, "remove_line_error", False):
        raise UsageError("give --encoder or --remove-line-error, not both")
    from planetias.scenarios.recordings.recording_io import MAX_RECORDING_BYTES

    if isinstance(getattr(args, "recording", None), str):
        check_input_file(args.recording, "recording", MAX_RECORDING_BYTES)
    if getattr(args, "encoder", None) is not None:
        from planetias.scenarios.recordings.encoder_calibration_file import read_encoder_calibration

        read_encoder_calibration(args.encoder)


def add_clock_option(parser) -> None:
    """``--clock-hz``: the counter's clock of recordings of ticks that do not say it."""
    parser.add_argument(
        "--clock-hz",
        type=positive_float,
        metavar="HZ",
        help="the counter's clock [Hz] of a recording of ticks that does not say it (must "
        "agree with the file's, if it says)",
    )


def add_pulse_options(parser, line_error_note: str = "") -> None:
    """``--ppr``, ``--channel``, ``--repair``, ``--remove-line-error`` and ``--encoder``
    (shared with ``diagnose`` and ``identify``); ``line_error_note`` ends the help of
    ``--remove-line-error`` with what it does for that command."""
    parser.add_argument(
        "--channel",
        metavar="NAME|INDEX",
        help="the file's channel holding the encoder (a name or 0-based index); A,B[,Z] for "
        "sampled quadrature channels with an optional index, which fixes the line of the "
        "first pulse (default: pulse_times_s or ticks, else channels named A, B, Z)",
    )
    parser.add_argument(
        "--ppr",
        type=positive_int,
        metavar="N",
        help="encoder pulses per revolution (must agree with the file's, if it says)",
    )
    add_clock_option(parser)
    parser.add_argument(
        "--repair",
        action="store_true",
        help="fill missing pulses and drop doubled ones where that can be done (reported "
        "either way)",
    )
    parser.add_argument(
        "--remove-line-error",
        action="store_true",
        help="estimate the encoder's line-spacing error over whole revolutions and remove it "
        "(needs 3 revolutions; keeps the gear orders)" + line_error_note,
    )
    parser.add_argument(
        "--encoder",
        metavar="FILE.json",
        help="take the line errors of this calibration (planetias encoder-calibrate) out of "
        "the edge times before the IAS (its ppr must be the recording's)",
    )


def say_report(processed: ProcessedPulses, quiet: bool) -> None:
    """The quality report on stderr (unless quiet) and every warning (always)."""
    if not quiet:
        print(report_summary(processed.report), file=sys.stderr)
        if processed.encoder is not None:
            c = processed.encoder.calibration
            print(
                f"  line errors of {processed.encoder.path} taken out ({c.method}, "
                f"{c.pattern_rms * 1e6:.3g} urad rms, first line {processed.encoder.first_line})",
                file=sys.stderr,
            )
        if processed.line_error is not None:
            e = processed.line_error
            print(
                f"  line-spacing error removed: {e.rms_percent:.3g} % rms over "
                f"{e.n_revolutions} revolutions ({e.protected_orders.size} gear orders kept)",
                file=sys.stderr,
            )
    for warning in processed.warnings:
        print(f"planetias: warning: {processed.recording.source}: {warning}", file=sys.stderr)
