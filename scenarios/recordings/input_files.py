"""Files a command reads, opened the way hostile input needs: kind and size first.

Every reader of the project (recordings, scenario files, calibrations, line-error files,
manifests, batch results) goes through :func:`read_input_bytes`, which

* refuses what is not a regular file before opening it (a FIFO blocks an ``open`` forever, a
  device such as ``/dev/zero`` never ends, a folder is not a file), following symbolic links
  to what they name, and checks again on the open descriptor (a file swapped for a FIFO
  between the two cannot block: it is opened without waiting);
* refuses a file larger than the reader's limit before reading a byte of it, and reads at
  most the limit (a file that grows while it is read is cut there and refused);
* turns a permission error into bad input (``PermissionError`` is an ``OSError``, which the
  command line would report as a failed computation).

:func:`shown_path` is a path as a one-line message may show it: undecodable bytes of a file
name escaped, at most 200 characters. :func:`parse_json` parses JSON of a bounded depth with
finite numbers only (Python's parser raises ``RecursionError`` on 100 000 nested brackets, and
reads ``1e400`` as infinity).
"""

from __future__ import annotations

import json
import math
import os
import stat
from typing import Any

__all__ = [
    "MAX_JSON_DEPTH",
    "InputFileError",
    "check_input_file",
    "parse_json",
    "read_input_bytes",
    "read_input_text",
    "shown",
    "shown_path",
]

#: Most nesting levels of a JSON document read (a calibration is 2 deep, metadata a few).
MAX_JSON_DEPTH = 32

#: Longest path shown in a message [characters].
_SHOWN = 200


class InputFileError(ValueError):
    """A file that cannot be read as an input, one line naming it (exit code 2)."""


def shown_path(path: Any) -> str:
    """``path`` for a one-line message: undecodable bytes as ``\\xNN``, at most 200 characters."""
    text = os.fsdecode(path) if isinstance(path, bytes | os.PathLike) else str(path)
    text = text.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    return text if len(text) <= _SHOWN else f"{text[: _SHOWN - 20]}...{text[-17:]}"


def shown(value: Any, width: int = 60) -> str:
    """``repr(value)`` for a one-line message, at most ``width`` characters of it (a value read
    from a file may be of any length)."""
    text = repr(value)
    text = "".join(c if c.isprintable() else "?" for c in text)
    return text if len(text) <= width else f"{text[: width - 15]}... ({len(text)} characters)"


def _kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def check_input_file(path: Any, what: str, limit: int | None = None) -> os.stat_result:
    """The ``stat`` of an input that is a regular file of at most ``limit`` bytes.

    Parameters
    ----------
    path : path-like
        The file (a symbolic link is followed to what it names).
    what : str
        What the file is for, for messages ("recording", "--encoder", ...).
    limit : int, optional
        Largest size accepted [bytes].

    Raises
    ------
    FileNotFoundError
        No such file (the command line reports it as bad input).
    InputFileError
        Not a regular file, too large, or not readable: one line.
    """
    shown = shown_path(path)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise FileNotFoundError(2, "No such file or directory", shown) from None
    except PermissionError:
        raise InputFileError(f"{what} {shown}: permission denied") from None
    except (OSError, ValueError) as error:  # a name too long, a NUL byte, a loop of links
        reason = getattr(error, "strerror", None) or str(error)
        raise InputFileError(f"{what} {shown}: cannot be read ({reason})") from None
    _check_stat(info, shown, what, limit)
    return info


def _check_stat(info: os.stat_result, shown: str, what: str, limit: int | None) -> None:
    if not stat.S_ISREG(info.st_mode):
        raise InputFileError(f"{what} {shown}: is {_kind(info.st_mode)}, not a file")
    if limit is not None and info.st_size > limit:
        raise InputFileError(
            f"{what} {shown}: is {info.st_size} bytes, more than the {limit} bytes such a file "
            "may have"
        )


def _open(path: Any, flags: int) -> int:
    return os.open(path, flags)


def read_input_bytes(path: Any, what: str, limit: int) -> bytes:
    """The bytes of an input file, checked first (:func:`check_input_file`), at most ``limit``.

    Raises
    ------
    FileNotFoundError, InputFileError
        As :func:`check_input_file`; also a file that grew past ``limit`` while read.
    """
    shown = shown_path(path)
    check_input_file(path, what, limit)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        descriptor = _open(path, flags)
    except FileNotFoundError:
        raise FileNotFoundError(2, "No such file or directory", shown) from None
    except PermissionError:
        raise InputFileError(f"{what} {shown}: permission denied") from None
    except OSError as error:
        raise InputFileError(f"{what} {shown}: cannot be read ({error.strerror})") from None
    try:
        _check_stat(os.fstat(descriptor), shown, what, limit)  # the file opened is the one checked
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(descriptor, min(1 << 24, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as error:
        raise InputFileError(f"{what} {shown}: cannot be read ({error.strerror})") from None
    finally:
        os.close(descriptor)
    if size > limit:
        raise InputFileError(f"{what} {shown}: grew past the {limit} bytes such a file may have")
    return b"".join(chunks)


def read_input_text(path: Any, what: str, limit: int, encoding: str = "utf-8") -> str:
    """An input file's text (:func:`read_input_bytes`), refused when it is not ``encoding``."""
    data = read_input_bytes(path, what, limit)
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as error:
        raise InputFileError(
            f"{what} {shown_path(path)}: is not UTF-8 text (byte {error.start})"
        ) from None


def _refuse_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text[:40]} is not a finite number (beyond 1.8e308)")
    return value


def _depth(document: Any) -> int:
    """Nesting depth of parsed JSON, without recursion."""
    deepest, stack = 0, [(document, 1)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, dict | list):
            deepest = max(deepest, level)
            children = item.values() if isinstance(item, dict) else item
            stack.extend((child, level + 1) for child in children if isinstance(child, dict | list))
    return deepest


def parse_json(text: str, where: str, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """JSON data of at most ``max_depth`` levels whose numbers are all finite.

    Raises
    ------
    ValueError
        One line: ``where: not JSON (...)``, nested too deeply, or a non-finite number.
    """
    try:
        document = json.loads(text, parse_constant=_refuse_constant, parse_float=_finite_float)
    except json.JSONDecodeError as error:
        raise ValueError(f"{where}: not JSON (line {error.lineno}: {error.msg})") from None
    except RecursionError:
        raise ValueError(f"{where}: JSON nested more than {max_depth} levels deep") from None
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from None
    if _depth(document) > max_depth:  # deeper data would overflow the recursive writers
        raise ValueError(f"{where}: JSON nested more than {max_depth} levels deep")
    return document
