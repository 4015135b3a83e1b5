"""Atomic file output: a file is either its old self or its complete new self, never half.

Each file is written to a temporary file in the same folder, flushed to disk and moved over
the target with :func:`os.replace` (atomic on POSIX and Windows within one file system).
Any exception, Ctrl-C (``KeyboardInterrupt``) included, removes the temporary file and
leaves the target untouched.

>>> with atomic_output_dir("out") as out:          # doctest: +SKIP
...     out.write_json("summary.json", summary)
...     save_figure(figure, out.path("fig2.png"))   # a staging path (figure_io)
>>> out.written                                     # doctest: +SKIP
[PosixPath('out/fig2.png'), PosixPath('out/summary.json')]

:func:`atomic_output_dir` stages a whole directory's worth of outputs in a hidden folder
inside the target and moves them in only when the block completes, so a crash or Ctrl-C in
the middle of a run leaves no new file at all (and no half-written one, ever). The set is a
unit: the folder's manifest (``.planetias-manifest.json``) lists the files of the last run,
and the files of that earlier set that the new run does not write are removed when it moves
in, so old figures never stand beside a new summary. :func:`atomic_write_files` does the same
for a few files in one folder (a recording and its truth file).

No output replaces or removes a file the running command reads: the command line registers
its inputs (:func:`protected_inputs`, :func:`protect_input`; ``planetias.commands.output_checks``
refuses such an output before any work), and every writer here checks its targets against
them again before it moves a file in (:class:`InputOverwriteError`).

Temporary names carry the process id (``.planetias-tmp-<pid>-...``); those of a process that
no longer runs (a SIGKILL, a power loss) are removed by the next write into the same folder.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

__all__ = [
    "InputOverwriteError",
    "OutputDir",
    "atomic_open",
    "atomic_output_dir",
    "atomic_write_bytes",
    "atomic_write_files",
    "atomic_write_json",
    "atomic_write_text",
    "is_input",
    "protect_input",
    "protected_inputs",
    "remove_stale_temporaries",
]

#: The files the running command reads (``(st_dev, st_ino)`` and their paths).
_INPUTS: dict[tuple[int, int], str] = {}


class InputOverwriteError(ValueError):
    """An output that would replace or remove one of the command's inputs (exit code 2)."""


@contextlib.contextmanager
def protected_inputs() -> Iterator[None]:
    """While the block runs, files given to :func:`protect_input` are never written over."""
    saved = dict(_INPUTS)
    _INPUTS.clear()
    try:
        yield
    finally:
        _INPUTS.clear()
        _INPUTS.update(saved)


def protect_input(path: str | os.PathLike[str]) -> None:
    """Register a file the command reads (one that does not exist, or a folder, is skipped)."""
    try:
        info = os.stat(path)
    except (OSError, ValueError):
        return
    if not os.path.isdir(path):
        _INPUTS[(info.st_dev, info.st_ino)] = str(path)


def is_input(path: str | os.PathLike[str]) -> str | None:
    """The registered input that ``path`` is (the same file, by device and inode), or None."""
    if not _INPUTS:
        return None
    try:
        info = os.stat(path)
    except (OSError, ValueError):
        return None
    return _INPUTS.get((info.st_dev, info.st_ino))


def _refuse_input(target: Path) -> None:
    source = is_input(target)
    if source is not None:
        raise InputOverwriteError(
            f"{target} is the input {source}: a command never writes over its own input"
        )


_TEMP_PREFIX = ".planetias-tmp-"
MANIFEST = ".planetias-manifest.json"
"""The file in an output folder that lists the files of its last run."""


def _temp_prefix() -> str:
    return f"{_TEMP_PREFIX}{os.getpid()}-"


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # exists (another user's) or cannot be told: leave it
    return True


def remove_stale_temporaries(folder: str | os.PathLike[str]) -> list[Path]:
    """Remove ``.planetias-tmp-<pid>-*`` files and folders of processes that no longer run.

    Returns
    -------
    list of Path
        What was removed (names without a process id, from older versions, are left).
    """
    removed = []
    try:
        entries = list(Path(folder).iterdir())
    except OSError:
        return removed
    for entry in entries:
        if not entry.name.startswith(_TEMP_PREFIX):
            continue
        pid_text = entry.name[len(_TEMP_PREFIX) :].partition("-")[0]
        if not pid_text.isdigit() or _alive(int(pid_text)):
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            with contextlib.suppress(OSError):
                entry.unlink()
        removed.append(entry)
    return removed


def _umask_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def atomic_open(
    path: str | os.PathLike[str], mode: str = "w", encoding: str | None = "utf-8"
) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on success it replaces ``path`` atomically.

    Parameters
    ----------
    path : path-like
        The final file. Its folder must exist.
    mode : {'w', 'wb'}
        Text or binary writing.
    encoding : str or None
        Text encoding (ignored in binary mode).

    Yields
    ------
    file object
        Write to it; it is flushed, fsynced and moved to ``path`` when the block ends
        without an exception, and deleted otherwise.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"{mode=} must be 'w' or 'wb'")
    target = Path(path)
    _refuse_input(target)
    remove_stale_temporaries(target.parent)
    fd, temp = tempfile.mkstemp(prefix=_temp_prefix() + target.name + ".", dir=target.parent)
    try:
        text = mode == "w"
        with os.fdopen(fd, mode, encoding=encoding if text else None) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temp, _umask_mode())
        os.replace(temp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temp)
        raise


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; return the path."""
    with atomic_open(path, "wb") as handle:
        handle.write(data)
    return Path(path)


def atomic_write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; return the path."""
    with atomic_open(path, "w", encoding=encoding) as handle:
        handle.write(text)
    return Path(path)


def atomic_write_json(path: str | os.PathLike[str], obj: Any, indent: int = 2) -> Path:
    """Write ``obj`` as strict JSON (no NaN/Infinity) to ``path`` atomically."""
    text = json.dumps(obj, indent=indent, allow_nan=False) + "\n"
    return atomic_write_text(path, text)


def atomic_write_files(files: dict[str | os.PathLike[str], bytes]) -> list[Path]:
    """Write several files as a unit: all to temporaries first, then each moved in.

    Parameters
    ----------
    files : dict of path -> bytes
        The files, moved in the order given (put the one the others describe first: the
        recording before its truth file). Their folders must exist.

    Returns
    -------
    list of Path
        The paths written.

    Notes
    -----
    Nothing is replaced until every temporary is written and flushed to disk, so a failure
    or Ctrl-C while writing leaves every old file as it was. Only a hard kill between the
    moves (microseconds) can leave some new files beside old ones.
    """
    staged: list[tuple[str, Path]] = []
    try:
        for path in files:
            _refuse_input(Path(path))
        for path, data in files.items():
            target = Path(path)
            remove_stale_temporaries(target.parent)
            fd, temp = tempfile.mkstemp(
                prefix=_temp_prefix() + target.name + ".", dir=target.parent
            )
            staged.append((temp, target))
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
                handle.flush()
                os.fsync(handle.fileno())
            os.chmod(temp, _umask_mode())
        for temp, target in staged:
            os.replace(temp, target)
    except BaseException:
        for temp, _ in staged:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(temp)
        raise
    return [target for _, target in staged]


class OutputDir:
    """A staging folder whose files move into ``target`` when :func:`atomic_output_dir` ends.

    Parameters
    ----------
    target : Path
        The final folder.
    staging : Path
        The hidden staging folder (inside ``target``, so on the same file system).
    """

    def __init__(self, target: Path, staging: Path):
        self.target = target
        self.staging = staging
        self.written: list[Path] = []

    def path(self, name: str) -> Path:
        """A staging path for ``name`` (relative, may contain sub-folders) to write to."""
        relative = Path(name)
        if relative.is_absolute() or ".." in relative.parts:
            raise ValueError(f"{name=} must be a relative path inside the output folder")
        staged = self.staging / relative
        staged.parent.mkdir(parents=True, exist_ok=True)
        return staged

    def write_text(self, name: str, text: str, encoding: str = "utf-8") -> Path:
        """Stage a text file; return its final path."""
        self.path(name).write_text(text, encoding=encoding)
        return self.target / name

    def write_bytes(self, name: str, data: bytes) -> Path:
        """Stage a binary file; return its final path."""
        self.path(name).write_bytes(data)
        return self.target / name

    def write_json(self, name: str, obj: Any, indent: int = 2) -> Path:
        """Stage ``obj`` as strict JSON; return its final path."""
        return self.write_text(name, json.dumps(obj, indent=indent, allow_nan=False) + "\n")

    def _previous_set(self) -> list[str]:
        try:
            listed = json.loads((self.target / MANIFEST).read_text(encoding="utf-8"))["files"]
        except (OSError, ValueError, KeyError, TypeError):
            return []
        if not isinstance(listed, list):
            return []
        names = []
        for name in listed:
            if not isinstance(name, str):
                continue
            relative = Path(name)
            if relative.is_absolute() or ".." in relative.parts or not relative.parts:
                continue  # a manifest never names files outside the folder
            names.append(relative.as_posix())
        return names

    def _commit(self) -> None:
        mode = _umask_mode()
        staged = sorted(p for p in self.staging.rglob("*") if p.is_file())
        for file in staged:
            with open(file, "rb") as handle:
                os.fsync(handle.fileno())
        names = [file.relative_to(self.staging).as_posix() for file in staged]
        for name in names:
            _refuse_input(self.target / name)
        manifest = self.staging / MANIFEST
        manifest.write_text(json.dumps({"files": names}, indent=2) + "\n", encoding="utf-8")
        previous = self._previous_set()
        for file in staged:
            final = self.target / file.relative_to(self.staging)
            final.parent.mkdir(parents=True, exist_ok=True)
            os.chmod(file, mode)
            os.replace(file, final)
            self.written.append(final)
        os.chmod(manifest, mode)
        os.replace(manifest, self.target / MANIFEST)
        for name in sorted(set(previous) - set(names)):
            old = self.target / name
            if old.is_file() and not old.is_symlink() and is_input(old) is None:
                with contextlib.suppress(OSError):
                    old.unlink()


@contextlib.contextmanager
def atomic_output_dir(path: str | os.PathLike[str]) -> Iterator[OutputDir]:
    """Stage a directory's worth of outputs and move them into ``path`` only on success.

    Parameters
    ----------
    path : path-like
        The output folder (created with its parents if needed). Files of the same name are
        replaced; files of the previous run's set (listed in its manifest) that this run does
        not write are removed; other files are kept.

    Yields
    ------
    OutputDir
        Stage files with its ``write_*`` methods or at ``out.path(name)``; after the block,
        ``out.written`` lists the final paths.

    Notes
    -----
    Each file is replaced atomically; the set is moved in after everything was written, so
    an exception or Ctrl-C inside the block leaves the folder as it was. Only a hard kill
    (SIGKILL, power loss) can leave the hidden ``.planetias-tmp-<pid>-*`` staging folder
    behind, never a half-written output file; the next run into the folder removes it.
    """
    target = Path(path)
    created = []  # folders made here, removed again if the run fails
    folder = target
    while not folder.exists() and folder.parent != folder:
        created.append(folder)
        folder = folder.parent
    target.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(target)
    staging = Path(tempfile.mkdtemp(prefix=_temp_prefix(), dir=target))
    out = OutputDir(target, staging)
    try:
        yield out
        out._commit()
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        for made in created:  # innermost first; only while empty
            with contextlib.suppress(OSError):
                made.rmdir()
        raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
