"""The ``planetias`` command line: it parses, calls the API and the rooms, prints and writes.

Subcommands live in the modules of :mod:`planetias.commands` (files
``planetias/commands/<topic>.py``), found and imported when the parser is built, not when this
module is imported. To add a command, create such a file with a ``register`` function::

    # planetias/commands/simulate.py
    from .support import CommandFailed, add_command, emit_json, load_from_args

    def register(subparsers):
        parser = add_command(subparsers, "simulate", run, help="simulate the carrier IAS")
        parser.add_argument("--out", metavar="DIR", help="...")

    def run(args):
        import planetias                       # heavy imports inside the handler
        scenario = load_from_args(args)        # SCENARIO and --set are already parsed
        result = planetias.simulate(scenario, quiet=args.quiet)
        if args.json:
            emit_json(result.to_dict())
        return 0

``add_command`` gives every command ``SCENARIO``, repeated ``--set KEY=VALUE``, ``--json``,
``--quiet``, ``-v`` and ``--traceback``. Nothing else needs editing. Keep imports of heavy
modules (casadi, matplotlib) inside the handler so that every command starts fast; a command
computes nothing itself.

Exit codes, the same in every command: 0 success; 1 a failed computation
(:class:`CommandFailed`, a simulation or fit that could not be done, ``OSError`` while
writing) or an internal error (a bug: "internal error ..., rerun with --traceback"); 2 bad
input (the project's own input errors: command line, scenario file, ``--set``, a recording, an
``--out`` that cannot be written or is an input); 130 interrupted (Ctrl-C; 143 for SIGTERM).
Errors are one line on stderr, ``planetias: error: <message>``; ``--traceback`` adds the
traceback.

Ctrl-C inside CasADi's SUNDIALS integrators comes back as a ``RuntimeError`` (or a
simulation error built from it), not a ``KeyboardInterrupt``: :func:`main` installs its own
SIGINT handler that records the signal before raising, and whatever error follows a recorded
signal is reported as an interrupt, never as a failed computation.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import importlib
import os
import pkgutil
import re
import signal
import sys
import traceback
from collections.abc import Sequence
from typing import ClassVar

from .commands.support import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    CommandFailed,
    UsageError,
)

__all__ = ["build_parser", "command_modules", "main"]

PROG = "planetias"
COMMANDS_PACKAGE = "planetias.commands"
#: Modules of the commands package that are not commands.
NOT_COMMANDS = frozenset({"support"})


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser that raises :class:`UsageError` instead of printing and exiting."""

    #: The command line being parsed (set by :func:`_run`), to name unknown options.
    argv: ClassVar[list[str]] = []

    def _command_parser(self) -> argparse.ArgumentParser | None:
        for action in self._actions:
            if isinstance(action, argparse._SubParsersAction):
                for token in self.argv:
                    if token in action.choices:
                        return action.choices[token]
        return None

    def _unknown_options(self) -> list[str]:
        if self._subparsers is not None:  # the top level: ask the command's parser
            command = self._command_parser()
            return command._unknown_options() if isinstance(command, _Parser) else []
        known = set(self._option_string_actions)
        notes = []
        for token in self.argv:
            if token == "--":
                break
            name = token.partition("=")[0]
            if not name.startswith("-") or name in known or re.fullmatch(r"-\d.*", name):
                continue
            close = difflib.get_close_matches(name, sorted(known), n=1, cutoff=0.6)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            notes.append(f"unknown option '{name}'{hint}")
        return notes

    def error(self, message: str) -> None:  # type: ignore[override]
        choice = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if choice:
            options = re.findall(r"'([^']*)'", choice.group(2))
            close = difflib.get_close_matches(choice.group(1), options, n=1)
            if close:
                message += f"; did you mean '{close[0]}'?"
        unknown = self._unknown_options()
        command = self._command_parser() if self._subparsers is not None else None
        prog = command.prog if unknown and command is not None else self.prog
        if unknown and message.startswith("unrecognized arguments"):
            hints = [note.partition(" (")[2].rstrip(")") for note in unknown if " (" in note]
            message += f" ({'; '.join(hints)})" if hints else ""
        elif unknown:
            message = f"{'; '.join(unknown)}; {message}"
        raise UsageError(f"{message} (see '{prog} --help')")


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

    parser = _Parser(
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


def _say(message: str) -> None:
    text = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
    # echoed input may hold control characters (a terminal escape): show them escaped
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    print(f"{PROG}: error: {text}", file=sys.stderr)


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


def _run(argv: list[str]) -> int:
    parser, broken = build_parser()
    _Parser.argv = argv
    try:
        args = parser.parse_args(argv)
    except UsageError as error:
        note = f" [unavailable command modules: {'; '.join(broken)}]" if broken else ""
        _say(f"{error}{note}")
        return EXIT_USAGE
    finally:
        _Parser.argv = []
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
    try:
        with _logging(getattr(args, "verbose", 0)):
            code = args.handler(args)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as error:  # reported as one line below
        interrupted = _interrupted_code()
        if interrupted is not None:  # "solver failed" after Ctrl-C is an interrupt
            return interrupted
        return _report(error, args)
    return EXIT_OK if code is None else int(code)


def _project_files() -> set[str]:
    """The source files of the loaded ``planetias`` modules."""
    files = set()
    for name, module in list(sys.modules.items()):
        if (name == "planetias" or name.startswith("planetias.")) and module is not None:
            path = getattr(module, "__file__", None)
            if path:
                files.add(os.path.realpath(path))
    return files


def _raised_by_project(error: BaseException) -> bool:
    """Whether ``error`` was raised on purpose by planetias code: the innermost frame of its
    traceback is a ``raise`` statement in a planetias module (not numpy's broadcasting, not an
    unpacking or a conversion gone wrong in our own code)."""
    frames = traceback.extract_tb(error.__traceback__)
    if not frames:
        return False
    last = frames[-1]
    if os.path.realpath(last.filename) not in _project_files():
        return False
    return (last.line or "").lstrip().startswith("raise")


def _input_error(error: BaseException) -> bool:
    """The project's own input errors: exit 2."""
    import yaml

    from planetias.scenarios.errors import ScenarioError

    if isinstance(error, (UsageError, ScenarioError, yaml.YAMLError, FileNotFoundError)):
        return True
    kinds = {type(error).__module__.split(".")[0]}
    if isinstance(error, ValueError) and "planetias" in kinds:  # RecordingError, ...
        return True
    return isinstance(error, (ValueError, TypeError)) and _raised_by_project(error)


def _failed_computation(error: BaseException) -> bool:
    """A computation that could not be done: exit 1 with its message."""
    if isinstance(error, CommandFailed):
        return True
    in_project = type(error).__module__.split(".")[0] == "planetias"
    if isinstance(error, RuntimeError) and (in_project or _raised_by_project(error)):
        return True  # SimulationError, ConvergenceError, a solver that gave up
    return isinstance(error, (OSError, MemoryError))


def _report(error: BaseException, args: argparse.Namespace) -> int:
    """One line on stderr for ``error`` and its exit code (the traceback with --traceback)."""
    if isinstance(error, BrokenPipeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_FAILED
    if not isinstance(error, Exception):
        raise error
    if getattr(args, "traceback", False):
        traceback.print_exception(error)
    if isinstance(error, FileNotFoundError):
        _say(f"{error.filename}: {error.strerror}" if error.filename else str(error))
        return EXIT_USAGE
    if _input_error(error):
        _say(str(error))
        return EXIT_USAGE
    if isinstance(error, CommandFailed):
        _say(str(error))
        return EXIT_FAILED
    if _failed_computation(error):
        _say(f"{args.command_name} failed: {type(error).__name__}: {error}")
        return EXIT_FAILED
    _say(
        f"internal error in '{args.command_name}': {type(error).__name__}: {error} "
        "(rerun with --traceback and report it)"
    )
    return EXIT_FAILED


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
