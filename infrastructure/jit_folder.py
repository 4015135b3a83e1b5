"""Where CasADi's JIT writes its temporary files: the cache's own ``jit/`` folder, never the
user's working directory.

CasADi's shell compiler writes the generated C source, the object file and the shared library
of a JIT build into the process's working directory, and removes them when the Function is
destroyed. An integrator serialized with its binary embedded (``jit_serialize='embed'``, the
compiled cache's entries) writes its library again on every load, into the folder it was
*built* in (an absolute path kept in the entry), making that folder again if it is gone. A
process that ends without destroying its Functions (interpreter shutdown with the integrator in
a module-level cache, a kill) leaves the files behind: measured with CasADi 3.8.2, the test
suite left 74 ``tmp_casadi_compiler_shell*.so`` (17-108 kB each) in the repository it ran in,
and an entry built in a folder since deleted made that folder again when it was loaded.

So every JIT build and every load of a cache entry runs with CasADi's ``jit_options
directory`` set to ``<cache root>/jit/`` *and* the working directory there (with a directory
given, CasADi still reserves the C source's temporary name in the working directory and never
removes it). What is left in ``jit/`` is the cache's: ``planetias cache clear`` deletes it,
and every eviction deletes what was not written for :data:`STALE_AFTER` (a library is
rewritten on every load, so one that old is loaded already or orphaned).
The folder follows the cache root's rules (:func:`.cache_entries.own_folder`: not a link, not
resolving elsewhere); when it cannot be used, a private folder under the system's temporary
directory is used for this process.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path

from .cache_entries import CacheFolderError, own_folder

__all__ = ["JIT_FILE", "STALE_AFTER", "clear_jit_folder", "jit_folder", "jit_options", "working_in"]

#: Names of the files CasADi's JIT writes (source, object, library: its prefix and mkstemp's six
#: characters), the only ones cleared.
JIT_FILE = re.compile(r"(jit_tmp|tmp_casadi_compiler_shell)[A-Za-z0-9]{6}\.(c|o|so|dylib|dll)")

#: Age after which an eviction deletes a JIT file [s].
STALE_AFTER = 3600.0

_CHDIR = threading.Lock()  # the working directory is the process's: one build at a time
_PRIVATE: list[Path] = []  # this process's fallback folder, made once

logger = logging.getLogger("planetias.infrastructure.compiled_cache")


def jit_folder(root: Path) -> Path:
    """The folder JIT builds write into [absolute path]: ``root/jit``, made if missing; a
    private temporary folder for this process when that one cannot be used (logged once).

    Absolute, because CasADi resolves its ``directory`` option against the working directory,
    which :func:`working_in` moves into the folder (a relative ``$PLANETIAS_CACHE_DIR`` put
    the files in ``jit/<root>/jit/``)."""
    folder = Path(os.path.abspath(root)) / "jit"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        own_folder(folder)
        if not os.access(folder, os.W_OK | os.X_OK):
            raise PermissionError(f"{folder} is not writable")
        return folder
    except (OSError, CacheFolderError) as error:
        if not _PRIVATE:
            _PRIVATE.append(Path(tempfile.mkdtemp(prefix="planetias-jit-")))
            logger.warning("fallback: JIT files in %s (%s)", _PRIVATE[0], error)
        return _PRIVATE[0]


def jit_options(options: dict, folder: Path) -> dict:
    """``options`` with CasADi's JIT pointed at ``folder`` (``jit_options['directory']``)."""
    inner = dict(options.get("jit_options", {}))
    inner["directory"] = str(folder) + os.sep
    return {**options, "jit_options": inner}


@contextlib.contextmanager
def working_in(folder: Path) -> Iterator[None]:
    """Run the block with ``folder`` as the working directory (one block at a time in this
    process), and the old one back after, also on an exception (a working directory that was
    deleted meanwhile cannot be gone back to: the process stays in ``folder``)."""
    with _CHDIR:
        try:
            old = os.getcwd()
        except FileNotFoundError:
            old = None
        os.chdir(folder)
        try:
            yield
        finally:
            if old is not None:
                with contextlib.suppress(OSError):
                    os.chdir(old)


def clear_jit_folder(root: Path, older_than: float | None = None) -> tuple[int, int]:
    """Delete the JIT's files in ``root/jit`` (regular files of :data:`JIT_FILE`'s names
    only): ``(removed, bytes)``. A library a running process has loaded stays mapped in it.

    Parameters
    ----------
    root : Path
        The cache root.
    older_than : float, optional
        Only files not written for this long [s] (a load rewrites its library, so a file
        that old is loaded already or left by a process that ended); None: every one.
    """
    folder = root / "jit"
    try:
        own_folder(folder)
        listing = list(os.scandir(folder))
    except (OSError, CacheFolderError):
        return 0, 0
    removed = freed = 0
    for item in listing:
        if not JIT_FILE.fullmatch(item.name) or not item.is_file(follow_symlinks=False):
            continue
        try:
            info = item.stat(follow_symlinks=False)
            if older_than is not None and time.time() - info.st_mtime < older_than:
                continue
            size = info.st_size
            os.unlink(item.path)
        except OSError:
            continue
        removed, freed = removed + 1, freed + size
    return removed, freed
