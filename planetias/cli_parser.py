"""The command line's argument parser: every mistake becomes a :class:`UsageError` (exit 2)
with a hint, the closest option or command when there is one."""

from __future__ import annotations

import argparse
import difflib
import re
from typing import ClassVar

from .commands.support import UsageError

__all__ = ["Parser"]


class Parser(argparse.ArgumentParser):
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
            return command._unknown_options() if isinstance(command, Parser) else []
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
