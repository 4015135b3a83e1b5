"""Compiled integrators kept on disk, so that a model is compiled by gcc once per machine.

CasADi's JIT (``jit=True``) writes the C code of an integrator's right-hand side and its
Jacobians, compiles it with gcc (0.6-1.3 s for the paper's 12-state model) and loads the
library, in every process that builds the integrator. Here the compiled integrator is
serialized with its binary embedded (CasADi's ``jit_serialize='embed'``) into a file named by
a hash of everything that determines the binary:

* the model's symbolic expression (the C code CasADi generates for the DAE's right-hand side,
  so another gear set, fault model or scaling is another entry; the ``Function``'s serialized
  form would do but is not deterministic: the same expression serialized after an
  integrator was built from it came out 30 % longer, measured),
* the integrator's plugin, output grid and options (tolerances, compiler flags),
* the CasADi version and the compiler (its resolved path, size and modification time).

A later build of the same integrator, in this process or another, deserializes it in a few
milliseconds instead of compiling. Each entry starts with a line holding the SHA-256 of its
payload; an entry whose payload does not match (a truncated copy, a disk error, an edit) is
rebuilt and written again. Writers never lock: each writes a temporary file in the cache
folder and moves it over the entry with :func:`os.replace` (atomic within one file system),
so concurrent writers of the same entry leave one complete copy, and a reader sees either no
entry or a whole one.

A large integrator (:data:`BACKGROUND_STATES`, the 156-state variational integrator) is
interpreted in the process that first needs it, while a detached process compiles its entry
(one at a time: a ``.building`` marker created exclusively); the processes after it load it
compiled, and the first picks it up too once it is written, between two fits
(:class:`CachedIntegrator`; a multiple-shooting identification that began interpreted
finishes compiled).

The folder: ``$PLANETIAS_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/planetias``, else
``~/.cache/planetias``; entries live in its ``compiled/`` subfolder and may be deleted at any
time. CasADi's own temporary files (the C source, object and library of a build, and
the library an entry writes when it is loaded) go to its ``jit/`` subfolder, never to the
working directory (:mod:`.jit_folder`). Every hit, miss and fallback is logged on the logger
``planetias.infrastructure.compiled_cache``
(INFO for hits and misses, WARNING when the cache cannot be used and the integrator is
compiled for this process only).

Only the program's own entries are ever deleted: a file is an entry when its name is the
integrator's name and 32 hex digits with ``.casadi``, it is a regular file (not a link) and it
starts with the entry header (:mod:`.cache_entries`); a ``compiled/`` that is a
symbolic link (or resolves outside the cache folder) is not the cache's own, and nothing is
listed, written or deleted through it.

The folder's size is bounded: ``$PLANETIAS_CACHE_MAX_MB`` [MiB], default
:data:`DEFAULT_LIMIT_MB` (2 GiB; the paper's state integrator is 0.8 MB, a variational one
4-5 MB). A hit sets its entry's modification time to now, and after every write the entries
least recently used (oldest modification time) are deleted until the rest fit, the one just
written always kept. Eviction takes no lock either: an entry deleted under another process's
feet is, to that process, a miss (it compiles and writes it again).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import logging
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from .cache_entries import ENTRY_FORMAT, CacheFolderError, own_entries, own_folder
from .jit_folder import STALE_AFTER, clear_jit_folder, jit_folder, jit_options, working_in

__all__ = [
    "BACKGROUND_STATES",
    "CACHE_ENV",
    "DEFAULT_LIMIT_MB",
    "LIMIT_ENV",
    "CacheFolderError",
    "CacheUsage",
    "CachedIntegrator",
    "cache_folder",
    "cache_limit",
    "cache_usage",
    "cached_integrator",
    "clear_cache",
    "entry_path",
    "evict",
]

#: Environment variable that names the cache folder (tests point it at a temporary folder).
CACHE_ENV = "PLANETIAS_CACHE_DIR"

#: Environment variable of the folder's size limit [MiB]; unset, empty or bad: the default.
LIMIT_ENV = "PLANETIAS_CACHE_MAX_MB"

#: The size limit when :data:`LIMIT_ENV` does not give one [MiB] (2 GiB).
DEFAULT_LIMIT_MB = 2048

#: From this many states on (the variational integrator: 156) the first build interprets and
#: the compilation runs in a detached process (gcc took 10-27 s for it against 0.5-1.3 s for
#: the 12-state integrator); later builds load the compiled entry.
BACKGROUND_STATES = 100

_JIT_OPTIONS = ("jit", "compiler", "jit_options")
_BUILDERS: list = []  # background compilers started here (kept: a dropped Popen warns)
_BUILDING_EXPIRY = 3600.0  # [s]
_FORMAT = ENTRY_FORMAT
_MIB = 2**20  # [bytes]
_SUFFIX = ".casadi"
_TEMP_PREFIX = ".tmp-"

logger = logging.getLogger("planetias.infrastructure.compiled_cache")


def cache_folder() -> Path:
    """The folder of compiled entries: ``$PLANETIAS_CACHE_DIR/compiled`` or the user's cache."""
    root = os.environ.get(CACHE_ENV)
    if not root:
        xdg = os.environ.get("XDG_CACHE_HOME")
        root = str(Path(xdg) / "planetias") if xdg else str(Path.home() / ".cache" / "planetias")
    return Path(root) / "compiled"


def cache_limit() -> int:
    """The folder's size limit [bytes]: ``$PLANETIAS_CACHE_MAX_MB`` [MiB] or the default.

    A value that is not a number >= 0 is logged as one warning line and the default
    (:data:`DEFAULT_LIMIT_MB`) is used: a typo in the environment never stops a fit.
    """
    text = os.environ.get(LIMIT_ENV, "").strip()
    if not text:
        return DEFAULT_LIMIT_MB * _MIB
    try:
        megabytes = float(text)
    except ValueError:
        megabytes = float("nan")
    if not 0.0 <= megabytes < float("inf"):
        logger.warning(
            "%s=%r is not a size in MiB (a number >= 0): using the default %d",
            LIMIT_ENV,
            text,
            DEFAULT_LIMIT_MB,
        )
        return DEFAULT_LIMIT_MB * _MIB
    return int(megabytes * _MIB)


@dataclass(frozen=True)
class CacheUsage:
    """What the compiled cache holds.

    Attributes
    ----------
    folder : Path
        :func:`cache_folder`.
    entries : int
        Number of entries.
    total_bytes : int
        Their total size [bytes].
    limit_bytes : int
        :func:`cache_limit` [bytes].
    """

    folder: Path
    entries: int
    total_bytes: int
    limit_bytes: int


def cache_usage() -> CacheUsage:
    """The folder, its number of entries, their total size and the limit.

    Raises
    ------
    CacheFolderError
        ``compiled/`` is not the cache's own.
    """
    folder = cache_folder()
    entries = own_entries(folder)
    return CacheUsage(folder, len(entries), sum(e[1] for e in entries), cache_limit())


def _remove(entries) -> tuple[int, int]:
    """Delete entries; ``(entries removed, bytes freed)`` (one already gone counts as removed)."""
    removed = freed = 0
    for _, size, path in entries:
        try:
            path.unlink()
        except FileNotFoundError:
            pass
        except OSError as error:
            logger.warning("cannot remove %s (%s)", path, error)
            continue
        removed, freed = removed + 1, freed + size
    return removed, freed


def evict(keep: Path | None = None) -> tuple[int, int]:
    """Delete the least recently used entries until the rest fit in :func:`cache_limit`.

    Parameters
    ----------
    keep : Path, optional
        An entry never deleted (the one just written), even if it alone exceeds the limit.

    Returns
    -------
    (int, int)
        Entries removed, bytes freed.
    """
    limit = cache_limit()
    try:
        entries = own_entries(cache_folder())
    except CacheFolderError as error:
        logger.warning("not evicting: %s", error)
        return 0, 0
    excess = sum(e[1] for e in entries) - limit
    doomed = []
    for entry in entries:
        if excess <= 0:
            break
        if entry[2] != keep:
            doomed.append(entry)
            excess -= entry[1]
    removed, freed = _remove(doomed)
    clear_jit_folder(cache_folder().parent, older_than=STALE_AFTER)  # a kill's leftovers
    if removed:
        logger.info(
            "evicted %d entries (%.3g MiB) to stay under %.3g MiB",
            removed,
            freed / _MIB,
            limit / _MIB,
        )
    return removed, freed


def clear_cache() -> tuple[int, int]:
    """Delete every entry this program wrote, and the JIT's files in the cache's ``jit/``
    (not the temporary files of writers at work, not any other file): (entries removed,
    bytes freed).

    Raises
    ------
    CacheFolderError
        ``compiled/`` is not the cache's own: nothing deleted.
    """
    removed, freed = _remove(own_entries(cache_folder()))
    return removed, freed + clear_jit_folder(cache_folder().parent)[1]


@functools.cache
def _compiler_identity(compiler: str) -> str:
    """The compiler's resolved path, size and modification time (``missing`` if absent).

    The resolved path names the version (``/usr/bin/x86_64-linux-gnu-gcc-12``) and an
    upgrade in place changes the size or time; reading them costs no subprocess (``gcc
    --version`` took 20-60 ms of a warm start on this machine).
    """
    path = shutil.which(compiler)
    if path is None:
        return f"{compiler}: missing"
    real = os.path.realpath(path)
    try:
        info = os.stat(real)
    except OSError:
        return f"{real}: unreadable"
    return f"{real} {info.st_size} {info.st_mtime_ns}"


def _key(name: str, plugin: str, dae: dict, t0: float, grid: np.ndarray, options: dict) -> str:
    rhs = ca.Function("dae", [dae["t"], dae["x"], dae["p"]], [dae["ode"]], ["t", "x", "p"], ["ode"])
    compiler = str(options.get("jit_options", {}).get("compiler", "gcc"))
    options = {**options, "jit_options": dict(options.get("jit_options", {}))}
    options["jit_options"].pop("directory", None)  # where it builds does not change the binary
    digest = hashlib.sha256()
    for part in (
        _FORMAT,
        ca.CasadiMeta.version(),
        _compiler_identity(compiler),
        name,
        plugin,
        repr(float(t0)),
        json.dumps(options, sort_keys=True, default=repr),
    ):
        digest.update(part.encode() + b"\0")
    digest.update(np.ascontiguousarray(grid, dtype=float).tobytes())
    generator = ca.CodeGenerator("dae")
    generator.add(rhs)
    digest.update(generator.dump().encode())  # C code: serialize() is not deterministic
    return digest.hexdigest()


def entry_path(name: str, key: str) -> Path:
    """The file of one entry [path]: the integrator's name and 32 hex digits of its key."""
    return cache_folder() / f"{name}-{key[:32]}{_SUFFIX}"


def _read(path: Path):
    """The entry's Function, or None when it is missing or corrupt (logged)."""
    try:
        own_folder(path.parent)
    except CacheFolderError as error:
        logger.warning("fallback: %s; compiling", error)
        return None
    try:
        blob = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as error:
        logger.warning("fallback: cannot read %s (%s); compiling", path, error)
        return None
    header, _, payload = blob.partition(b"\n")
    expected = f"{_FORMAT} sha256={hashlib.sha256(payload).hexdigest()}".encode()
    if header != expected:
        logger.warning("corrupt entry %s (checksum does not match): rebuilding it", path)
        return None
    try:
        with working_in(jit_folder(path.parent.parent)):  # its library is written on loading
            function = ca.Function.deserialize(payload.decode())
    except (RuntimeError, UnicodeDecodeError) as error:
        logger.warning("unreadable entry %s (%s): rebuilding it", path, error)
        return None
    with contextlib.suppress(OSError):  # used now: the last to be evicted (gone: no matter)
        os.utime(path)
    return function


def _write(path: Path, function) -> None:
    payload = function.serialize().encode()
    header = f"{_FORMAT} sha256={hashlib.sha256(payload).hexdigest()}\n".encode()
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        own_folder(path.parent)
    except CacheFolderError as error:
        raise OSError(str(error)) from None  # a fallback: compiled for this process only
    handle, temporary = tempfile.mkstemp(prefix=_TEMP_PREFIX, dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(header + payload)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise
    evict(keep=path)


def _compile_in_background(path: Path, name, plugin, dae, t0, grid, options) -> bool:
    """Start a detached process that compiles the entry (False: one already is).

    A marker ``ENTRY.building``, created exclusively (``O_EXCL``: one creator wins), keeps a
    second process from starting the same compilation; a marker older than
    :data:`_BUILDING_EXPIRY` is taken to be a dead builder's and replaced.
    """
    marker = path.with_name(path.name + ".building")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        own_folder(path.parent)
        with contextlib.suppress(FileNotFoundError):
            if time.time() - marker.stat().st_mtime > _BUILDING_EXPIRY:
                marker.unlink()
        os.close(os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return False
    except (OSError, CacheFolderError) as error:
        logger.warning("fallback: cannot compile %s in the background (%s)", name, error)
        return False
    rhs = ca.Function("dae", [dae["t"], dae["x"], dae["p"]], [dae["ode"]])
    spec = {
        "entry": str(path),
        "marker": str(marker),
        "name": name,
        "plugin": plugin,
        "t0": float(t0),
        "grid": np.asarray(grid, dtype=float).tolist(),
        "options": options,
        "dae": rhs.serialize(),
    }
    handle, spec_path = tempfile.mkstemp(prefix=_TEMP_PREFIX, suffix=".json", dir=path.parent)
    with os.fdopen(handle, "w") as stream:
        json.dump(spec, stream)
    _BUILDERS[:] = [b for b in _BUILDERS if b.poll() is None]
    _BUILDERS.append(
        subprocess.Popen(
            [sys.executable, "-m", __name__, spec_path],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,  # outlives this process, untouched by its Ctrl-C
        )
    )
    return True


def _background_main(spec_path: str) -> None:
    """The detached compiler: build the entry a spec file describes, then tidy up."""
    spec = json.loads(Path(spec_path).read_text())
    try:
        rhs = ca.Function.deserialize(spec["dae"])
        t, x, p = rhs.sx_in()
        dae = {"t": t, "x": x, "p": p, "ode": rhs(t, x, p)}
        options = {**spec["options"], "jit_serialize": "embed"}
        grid = np.array(spec["grid"])
        with working_in(Path(options["jit_options"]["directory"])):
            function = ca.integrator(spec["name"], spec["plugin"], dae, spec["t0"], grid, options)
        _write(Path(spec["entry"]), function)
    finally:
        for leftover in (spec_path, spec["marker"]):
            with contextlib.suppress(OSError):
                os.unlink(leftover)


@dataclass(frozen=True)
class CachedIntegrator:
    """An integrator from the cache, and the entry a background build will write for it.

    Attributes
    ----------
    function : casadi.Function
        The integrator to call now.
    pending : Path or None
        The entry being compiled in the background while ``function`` is interpreted; None
        when ``function`` is final.
    """

    function: object
    pending: Path | None = None

    def refreshed(self) -> CachedIntegrator:
        """The compiled integrator once its pending entry exists (a stat a call until then);
        itself while it does not. An entry that exists but cannot be read ends the wait."""
        if self.pending is None or not self.pending.exists():
            return self
        loaded = _read(self.pending)
        if loaded is None:
            return CachedIntegrator(self.function, None)
        logger.info("picked up %s, compiled in the background", self.pending.name)
        return CachedIntegrator(loaded, None)


def cached_integrator(
    name: str, plugin: str, dae: dict, t0: float, grid: np.ndarray, options: dict
) -> CachedIntegrator:
    """``casadi.integrator(name, plugin, dae, t0, grid, options)``, compiled once per machine.

    Parameters
    ----------
    name : str
        The integrator's name (also the entry's file name prefix).
    plugin : {'cvodes', 'idas'}
        SUNDIALS integrator.
    dae : dict
        ``{'t', 'x', 'p', 'ode'}`` of ``casadi.SX`` expressions.
    t0 : float
        Start of the integration [independent variable's unit, here rad of carrier].
    grid : ndarray
        Output grid [same unit].
    options : dict
        Integrator options. Without ``jit`` the integrator is built directly (nothing to
        compile, nothing cached).

    Returns
    -------
    CachedIntegrator
        The integrator, loaded from the cache when an entry of the same key exists; for a
        large one compiled in the background, the interpreted integrator and the entry to
        pick up later.

    Raises
    ------
    RuntimeError
        The build itself failed (no working compiler): the caller decides whether to
        interpret instead.
    """
    if not options.get("jit"):
        return CachedIntegrator(ca.integrator(name, plugin, dae, t0, grid, options))
    folder = jit_folder(cache_folder().parent)
    options = jit_options(options, folder)
    key = _key(name, plugin, dae, t0, grid, options)
    path = entry_path(name, key)
    start = time.perf_counter()
    function = _read(path)
    if function is not None:
        logger.info("hit %s (%.3f s to load)", path.name, time.perf_counter() - start)
        return CachedIntegrator(function)
    if dae["x"].numel() >= BACKGROUND_STATES:
        started = _compile_in_background(path, name, plugin, dae, t0, grid, options)
        logger.info(
            "miss %s: interpreted in this process, %s",
            path.name,
            "compiling in the background" if started else "already compiling elsewhere",
        )
        interpreted = {k: v for k, v in options.items() if k not in _JIT_OPTIONS}
        return CachedIntegrator(ca.integrator(name, plugin, dae, t0, grid, interpreted), path)
    with working_in(folder):
        function = ca.integrator(name, plugin, dae, t0, grid, {**options, "jit_serialize": "embed"})
    compiled = time.perf_counter() - start
    try:
        _write(path, function)
    except OSError as error:
        logger.warning(
            "fallback: compiled %s in %.2f s but cannot store it in %s (%s)",
            name,
            compiled,
            path.parent,
            error,
        )
        return CachedIntegrator(function)
    logger.info("miss %s: compiled in %.2f s and stored", path.name, compiled)
    return CachedIntegrator(function)


if __name__ == "__main__":
    _background_main(sys.argv[1])
