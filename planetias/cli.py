"""The ``planetias`` command line: it parses, calls the API and the rooms, prints and writes.

Exit codes, the same in every command (the README's table; :mod:`planetias.cli_errors`): 0
done, 1 a failed computation or an internal error, 2 bad input, 130 interrupted (143 SIGTERM).

Ctrl-C inside CasADi's SUNDIALS integrators comes back as a ``RuntimeError``, not a
``KeyboardInterrupt``: :func:`main`'s own SIGINT handler records the signal, and whatever error
follows it is reported as an interrupt, never as a failed computation.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import pkgutil
import signal
import sys
from collections.abc import Sequence

from .cli_errors import PROG, report, say
from .cli_parser import Parser
from .commands.support import (
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    UsageError,
)

__all__ = ["build_parser", "command_modules", "main"]

COMMANDS_PACKAGE = "planetias.commands"
#: Modules of the commands package that are not commands.
NOT_COMMANDS = frozenset({"support", "output_checks", "pulse_options", "identify_report"})


def command_modules() -> list[str]:
    """Names of the command modules, ``planetias.commands.*``, sorted."""
    package = importlib.import_module(COMMANDS_PACKAGE)
    return sorted(
        f"{package.__name__}.{info.name}"
        for info in pkgutil.iter_modules(package.__path__)
        if info.name not in NOT_COMMANDS and not info.name.startswith("_")
    )


def build_parser() -> tuple[argparse.ArgumentParser, list[str]]:
    """The argument parser with every registered command.

    Returns
    -------
    (ArgumentParser, list of str)
        The parser, and one line for each command module that failed to import or
        register (those commands are missing; the others work).
    """
    from planetias import __version__

    parser = Parser(
        prog=PROG,
        description="Planetary gearbox model and estimation workbench: a localized sun-gear "
        "fault versus sun eccentricity from the carrier's instantaneous angular speed.",
        epilog="Run 'planetias COMMAND --help' for a command's options.",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    broken = []
    for name in command_modules():
        try:
            importlib.import_module(name).register(subparsers)
        except Exception as error:  # one broken command module must not break the others
            broken.append(f"{name}: {type(error).__name__}: {error}")
    return parser, broken


class _Signals:
    """The last SIGINT/SIGTERM received while a command runs (0: none), and whether the
    interrupt was reported."""

    received = 0
    reported = False


def _interrupt(signum: int, frame: object) -> None:
    _Signals.received = signum
    raise KeyboardInterrupt  # unwinds context managers: atomic outputs clean up


def _terminate(signum: int, frame: object) -> None:
    _Signals.received = signum
    raise SystemExit(128 + signum)  # unwinds context managers: atomic outputs clean up


def _interrupted_code() -> int | None:
    """The exit code of a recorded signal (130 for SIGINT), or None."""
    signum = _Signals.received
    if not signum:
        return None
    if not _Signals.reported:
        print(f"{PROG}: interrupted", file=sys.stderr)
        _Signals.reported = True
    return EXIT_INTERRUPTED if signum == signal.SIGINT else 128 + signum


def _undecodable(argv: list[str]) -> str | None:
    """The first argument that is not valid UTF-8 (a file name with undecodable bytes), shown
    escaped, or None: such a name would fail in the middle of the run, when it is printed or
    written into an output."""
    for arg in argv:
        try:
            arg.encode("utf-8")
        except UnicodeEncodeError:
            return arg.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
    return None


def _run(argv: list[str]) -> int:
    bad = _undecodable(argv)
    if bad is not None:
        say(f"argument {bad[:200]!r} is not valid UTF-8 (undecodable bytes): rename the file")
        return EXIT_USAGE
    parser, broken = build_parser()
    Parser.argv = argv
    try:
        args = parser.parse_args(argv)
    except UsageError as error:
        note = f" [unavailable command modules: {'; '.join(broken)}]" if broken else ""
        say(f"{error}{note}")
        return EXIT_USAGE
    finally:
        Parser.argv = []
    code = _handle(args)
    interrupted = _interrupted_code()  # a signal the handler swallowed (CasADi does)
    return code if interrupted is None else interrupted


@contextlib.contextmanager
def _logging(verbosity: int):
    """Library log records on stderr while a command runs: -v steps, -vv details (without -v
    logging is left as it is)."""
    if verbosity <= 0:
        yield
        return
    import logging

    logger = logging.getLogger("planetias")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter(f"{PROG}: %(levelname)s: %(name)s: %(message)s"))
    level = logger.level
    logger.setLevel(logging.INFO if verbosity == 1 else logging.DEBUG)
    logger.addHandler(handler)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)


def _handle(args: argparse.Namespace) -> int:
    """Run the handler; every error becomes one line and an exit code."""
    from planetias.infrastructure.atomic import protected_inputs

    try:
        with _logging(getattr(args, "verbose", 0)), protected_inputs():
            code = args.handler(args)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as error:  # reported as one line below
        interrupted = _interrupted_code()
        if interrupted is not None:  # "solver failed" after Ctrl-C is an interrupt
            return interrupted
        return report(error, args)
    return EXIT_OK if code is None else int(code)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``planetias`` command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0 success, 1 failed computation, 2 bad input, 130 interrupted.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    # figures are written to files, never shown: a backend without a display, unless the
    # user chose one (the library's figure functions never select a backend)
    os.environ.setdefault("MPLBACKEND", "Agg")
    previous = {}
    _Signals.received, _Signals.reported = 0, False
    for signum, handler in ((signal.SIGTERM, _terminate), (signal.SIGINT, _interrupt)):
        try:
            previous[signum] = signal.signal(signum, handler)
        except (ValueError, OSError):  # not the main thread
            pass
    try:
        return _run(argv)
    except KeyboardInterrupt:
        if not _Signals.reported:
            print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except SystemExit as exit_:  # --help, --version, SIGTERM
        if _Signals.received and not _Signals.reported:
            print(f"{PROG}: interrupted", file=sys.stderr)
        return exit_.code if isinstance(exit_.code, int) else (0 if exit_.code is None else 1)
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        _Signals.received, _Signals.reported = 0, False


if __name__ == "__main__":
    sys.exit(main())
