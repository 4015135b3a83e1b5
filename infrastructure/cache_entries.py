"""Which files of the compiled cache are its own: the only ones it lists, evicts or clears.

A file is an entry of :mod:`.compiled_cache` when its name is the integrator's name and 32 hex
digits with ``.casadi``, it is a regular file (not a link), and it starts with the entry's
header (the format line and a SHA-256 of the payload). A ``compiled/`` folder that is a
symbolic link, or resolves outside the cache root, is not the cache's own: nothing is listed,
written or deleted through it (``cache clear`` once deleted every ``*.casadi`` there, its own
or not, and followed such a link out of the cache).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

__all__ = ["ENTRY_FORMAT", "CacheFolderError", "own_entries", "own_folder"]

#: The first words of every entry's header line.
ENTRY_FORMAT = "planetias-compiled-integrator 1"
_TEMP_PREFIX = ".tmp-"
_ENTRY_NAME = re.compile(r"[A-Za-z0-9_.+-]+-[0-9a-f]{32}\.casadi")
_HEADER = re.compile(re.escape(ENTRY_FORMAT.encode()) + rb" sha256=[0-9a-f]{64}\n")


class CacheFolderError(ValueError):
    """A ``compiled/`` folder that is not the cache's own (a link out of it)."""


def own_folder(folder: Path) -> Path:
    """``folder`` when it is the cache's own: not a symbolic link, inside its root.

    Raises
    ------
    CacheFolderError
        A link, or a folder that resolves outside ``folder.parent``.
    """
    if folder.is_symlink():
        raise CacheFolderError(
            f"{folder} is a symbolic link (to {os.readlink(folder)}), not the cache's own "
            "folder: nothing is listed, written or deleted through it"
        )
    if folder.exists():
        real, root = folder.resolve(), folder.parent.resolve()
        if real.parent != root:
            raise CacheFolderError(f"{folder} resolves to {real}, outside the cache {root}")
    return folder


def _is_entry(item: os.DirEntry) -> bool:
    """An entry this program wrote: its name, a regular file, and its header."""
    if not _ENTRY_NAME.fullmatch(item.name) or not item.is_file(follow_symlinks=False):
        return False
    try:
        with open(item.path, "rb") as stream:
            head = stream.read(len(ENTRY_FORMAT) + 73)
    except OSError:
        return False
    return _HEADER.fullmatch(head) is not None


def own_entries(folder: Path) -> list[tuple[int, int, Path]]:
    """``(mtime_ns, size [bytes], path)`` of each entry this program wrote, oldest first
    (temporaries, ``.building`` markers and any other file excluded; an entry gone while
    listing is left out).

    Raises
    ------
    CacheFolderError
        ``folder`` is not the cache's own (:func:`own_folder`).
    """
    found = []
    own_folder(folder)
    try:
        listing = list(os.scandir(folder))
    except OSError:  # no folder yet, or not a folder
        return []
    for item in listing:
        if item.name.startswith(_TEMP_PREFIX) or not _is_entry(item):
            continue
        try:
            info = item.stat(follow_symlinks=False)
        except OSError:
            continue
        found.append((info.st_mtime_ns, info.st_size, Path(item.path)))
    return sorted(found)
