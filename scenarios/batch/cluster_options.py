"""Where a batch or a sweep runs, checked before a cluster is touched: workers and addresses.

``--workers N`` starts N local worker processes, each with its own interpreter and models (a
few hundred MB); more than :data:`WORKERS_PER_CORE` per core only queue for the cores, and a
typo such as 1000000 would fork until the machine stops. ``--scheduler ADDRESS`` names a running
Dask scheduler: Dask itself waits 20 s on a port that refuses, and reads the first 8 bytes of an
answer as the length of a message to allocate (3 EiB from a web server), so the address is
parsed, connected to and its first bytes checked here, in about a second at most:

* ``tcp://HOST:PORT`` or ``HOST:PORT``: a TCP connection (2 s), then the scheduler's
  handshake, which it sends at once: an 8-byte little-endian length below a megabyte;
* ``tls://``, ``ws://``, ``wss://``: a TCP connection only (their bytes are encrypted or
  framed);
* anything else (``inproc://``, ``ucx://``, no port, an empty address): refused.
"""

from __future__ import annotations

import os
import socket
import struct

__all__ = ["MAX_HANDSHAKE_BYTES", "WORKERS_PER_CORE", "check_scheduler", "check_workers"]

#: Most local workers per core (``--workers``).
WORKERS_PER_CORE = 4

#: Largest first message accepted from a scheduler [bytes] (its handshake is about 60).
MAX_HANDSHAKE_BYTES = 1 << 20

#: Seconds to connect to a scheduler and to wait for its handshake.
_CONNECT_S = 2.0

_PROBED = ("tcp",)
_CONNECTED = ("tls", "ws", "wss")


def check_workers(workers: int) -> int:
    """``workers`` when it is a count of local worker processes this machine can run.

    Raises
    ------
    ValueError
        Negative, or more than :data:`WORKERS_PER_CORE` per core (the limit in the message).
    """
    cores = os.cpu_count() or 1
    most = WORKERS_PER_CORE * cores
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ValueError(f"--workers {workers!r} must be a whole number >= 0")
    if workers > most:
        raise ValueError(
            f"--workers {workers}: more than the {most} local worker processes this machine "
            f"can run ({WORKERS_PER_CORE} per core, {cores} cores); use --scheduler for a cluster"
        )
    return workers


def _split(address: str) -> tuple[str, str, int]:
    """``(protocol, host, port)`` of a scheduler address."""
    protocol, sep, rest = address.partition("://")
    if not sep:
        protocol, rest = "tcp", address
    if protocol not in (*_PROBED, *_CONNECTED):
        raise ValueError(
            f"--scheduler {address!r}: protocol {protocol!r} is not one of "
            f"{', '.join((*_PROBED, *_CONNECTED))} (a scheduler is tcp://HOST:PORT)"
        )
    host, colon, port = rest.rpartition(":")
    host = host.strip("[]")
    if not colon or not host or not port.isdigit() or not 0 < int(port) < 65536 or "/" in rest:
        raise ValueError(
            f"--scheduler {address!r}: expected tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786"
        )
    return protocol, host, int(port)


def check_scheduler(address: str) -> str:
    """``address`` when a Dask scheduler answers there (module docstring).

    Raises
    ------
    ValueError
        One line: a malformed address, a host that does not resolve, a port that refuses or
        does not answer in 2 s, or an answer that is not a Dask handshake.
    """
    if not isinstance(address, str) or not address.strip():
        raise ValueError(
            f"--scheduler {address!r}: give the scheduler's address, e.g. tcp://10.0.0.5:8786 "
            "(without --scheduler the batch runs on local workers)"
        )
    address = address.strip()
    protocol, host, port = _split(address)
    try:
        connection = socket.create_connection((host, port), timeout=_CONNECT_S)
    except socket.gaierror as error:
        raise ValueError(
            f"--scheduler {address!r}: unknown host {host!r} ({error.strerror})"
        ) from None
    except TimeoutError:
        raise ValueError(
            f"--scheduler {address!r}: no answer within {_CONNECT_S:g} s (a firewall, or no "
            "such host)"
        ) from None
    except OSError as error:
        raise ValueError(
            f"--scheduler {address!r}: cannot connect ({error.strerror or error}): is the "
            "scheduler running?"
        ) from None
    with connection:
        if protocol not in _PROBED:
            return address
        connection.settimeout(_CONNECT_S)
        head = b""
        try:
            while len(head) < 8:
                chunk = connection.recv(8 - len(head))
                if not chunk:
                    break
                head += chunk
        except TimeoutError:
            pass
        except OSError as error:
            raise ValueError(f"--scheduler {address!r}: {error.strerror or error}") from None
    if len(head) < 8:
        raise ValueError(
            f"--scheduler {address!r}: something listens there but sent no Dask handshake "
            f"within {_CONNECT_S:g} s: not a Dask scheduler"
        )
    (length,) = struct.unpack("<Q", head)
    if not 0 < length <= MAX_HANDSHAKE_BYTES:
        shown = head.decode("ascii", "replace")
        shown = "".join(c if c.isprintable() else "?" for c in shown)
        raise ValueError(
            f"--scheduler {address!r}: the answer ({shown!r}...) is not a Dask handshake: "
            "not a Dask scheduler"
        )
    return address
