"""``planetias cache info|clear``: the compiled-model cache's folder, size and limit.

The cache (:mod:`planetias.infrastructure.compiled_cache`) keeps each JIT-compiled integrator on
disk so
that a model is compiled once per machine; ``$PLANETIAS_CACHE_DIR`` moves it and
``$PLANETIAS_CACHE_MAX_MB`` bounds it (least recently used entries go first). ``info`` prints
the folder, the number of entries, their total size and the limit; ``clear`` deletes every
entry (the next identification compiles again).

Exit codes: 0.
"""

from __future__ import annotations

from typing import Any

from .support import add_command, emit_json, format_mapping

__all__ = ["register"]

_MIB = 2**20  # [bytes]


def register(subparsers: Any) -> None:
    """Add the ``cache`` command."""
    parser = add_command(
        subparsers,
        "cache",
        cache_command,
        scenario=False,
        help="the compiled-model cache: its folder, size and limit, or clear it",
        description="info: the folder of compiled integrators ($PLANETIAS_CACHE_DIR, else "
        "the user's cache folder), its entries, their total size and the size limit "
        "($PLANETIAS_CACHE_MAX_MB, default 2048 MiB; the least recently used entries are "
        "evicted beyond it). clear: delete every entry.",
    )
    parser.add_argument("action", choices=("info", "clear"), help="what to do")


def cache_command(args) -> int:
    """Print the cache's usage, or clear it."""
    from planetias.infrastructure.compiled_cache import LIMIT_ENV, cache_usage, clear_cache

    if args.action == "clear":
        removed, freed = clear_cache()
        usage = cache_usage()
        if args.json:
            emit_json({"folder": str(usage.folder), "removed": removed, "freed_bytes": freed})
        else:
            print(f"removed {removed} entries ({freed / _MIB:.1f} MiB) from {usage.folder}")
        return 0
    usage = cache_usage()
    if args.json:
        emit_json(
            {
                "folder": str(usage.folder),
                "entries": usage.entries,
                "total_bytes": usage.total_bytes,
                "limit_bytes": usage.limit_bytes,
            }
        )
        return 0
    print(
        format_mapping(
            {
                "folder": str(usage.folder),
                "entries": usage.entries,
                "total": f"{usage.total_bytes / _MIB:.1f} MiB",
                "limit": f"{usage.limit_bytes / _MIB:.0f} MiB (${LIMIT_ENV})",
            }
        )
    )
    return 0
