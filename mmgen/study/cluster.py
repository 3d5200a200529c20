"""Dask clusters for the study's campaigns: connecting to a scheduler, and a worker's cached state.

``mmgen sweep --scheduler`` sends its points and ``mmgen tune --scheduler``
its searches to the workers of a Dask scheduler (``dask scheduler`` and
``dask worker ADDRESS`` started by the user, on any machines that have the
same mmgen installed). :func:`connect` reaches the scheduler before any
work, so that an address with nothing behind it fails in seconds instead
of after planning. A worker process keeps what it builds for one robot
(the robot, its compiled rollouts) in :func:`worker_cached` and reuses it
for every later task that needs the same (kept for the life of the worker
process: a worker serves one campaign's robot at a time in practice).

A controller registered from Python (a plug-in) is known to a worker only
if the worker imports the module that registers it (``dask worker
--preload MODULE``); local forked workers inherit the registry.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import socket
import struct
import threading
import time

from .._version import __version__
from ..errors import MmgenError
from ..fsutil import describe

__all__ = ["SCHEDULER_TIMEOUT", "HANDSHAKE_MAX", "SchedulerError", "probe_scheduler", "connect", "worker_cached",
           "check_version", "fingerprint", "KEY_DIGITS"]


#: Seconds to wait for a Dask scheduler, for each of: the TCP connection, its handshake, the client's connection.
SCHEDULER_TIMEOUT = 10.0
#: Largest first message accepted from a scheduler, bytes (its handshake is about 60).
HANDSHAKE_MAX = 1 << 16


class SchedulerError(MmgenError, ConnectionError):
    """No Dask scheduler answers at the address given: nothing listens, or something else does."""


def _recv(sock: socket.socket, n: int, deadline: float) -> bytes:
    buf = b""
    while len(buf) < n:
        sock.settimeout(max(deadline - time.monotonic(), 0.001))
        chunk = sock.recv(n - len(buf))
        if not chunk:
            raise SchedulerError("closed the connection without a Dask handshake")
        buf += chunk
    return buf


def probe_scheduler(address: str, timeout: float | None = None) -> None:
    """SchedulerError unless a Dask scheduler's handshake comes from ``address`` within ``timeout`` s.

    A plain socket reads the scheduler's first message (it sends its
    handshake as soon as a connection opens: 8 bytes of length, then about
    60 bytes). Dask's own client would take the first 8 bytes of any other
    server (an HTTP reply, say) as the length to allocate, exabytes; here a
    length above :data:`HANDSHAKE_MAX` is refused, and nothing is unpickled.
    Only ``tcp://`` addresses are probed (TLS needs its own handshake first).

    Parameters
    ----------
    address : str
        ``tcp://host:port`` or ``host:port`` (port 8786 when left out).
    timeout : float or None
        s, for the connection and for the handshake each; None: :data:`SCHEDULER_TIMEOUT`.

    Raises
    ------
    SchedulerError
        Nothing listens there, or what answers is not a Dask scheduler.
    """
    from distributed.comm.addressing import parse_address, parse_host_port
    try:
        scheme, loc = parse_address(address)
        if scheme != "tcp":
            return
        host, port = parse_host_port(loc, default_port=8786)
    except (ValueError, TypeError) as exc:
        raise SchedulerError(f"not a scheduler address ({exc})") from None
    timeout = SCHEDULER_TIMEOUT if timeout is None else timeout
    deadline = time.monotonic() + timeout
    try:
        with socket.create_connection((host, port), timeout=timeout) as sock:
            (n,) = struct.unpack("<Q", _recv(sock, 8, deadline))
            if not 0 < n <= HANDSHAKE_MAX:
                raise SchedulerError("the server there does not speak Dask's protocol (its first message is not a "
                                     "Dask handshake)")
            body = _recv(sock, n, deadline)
    except SchedulerError:
        raise
    except TimeoutError:
        raise SchedulerError(f"no Dask handshake within {timeout:g} s (a server that is not a Dask scheduler, or "
                             "one that does not answer)") from None
    except OSError as exc:
        raise SchedulerError(f"cannot connect ({describe(exc)}); is `dask scheduler` running there?") from None
    info = None
    # Dask's frames: their count, each one's length (8-byte little-endian integers), then the frames;
    # the first one is the message, in msgpack. Read with bounds here, not by Dask's own reader.
    if n >= 16:
        nframes = struct.unpack_from("<Q", body)[0]
        if 1 <= nframes <= 16 and 8 * (nframes + 1) <= n:
            first = struct.unpack_from("<Q", body, 8)[0]
            start = 8 * (nframes + 1)
            if start + first <= n:
                try:
                    import msgpack
                    info = msgpack.unpackb(body[start:start + first], raw=False, strict_map_key=False)
                except Exception:  # any parse failure means the same: not a Dask handshake
                    info = None
    if not isinstance(info, dict) or "compression" not in info:
        raise SchedulerError("the server there does not speak Dask's protocol (its first message is not a Dask "
                             "handshake)")


def connect(address: str):
    """A Dask client of the scheduler at ``address``, after :func:`probe_scheduler`.

    Parameters
    ----------
    address : str
        The scheduler's address, as ``--scheduler`` takes it.

    Returns
    -------
    distributed.Client

    Raises
    ------
    SchedulerError
        No Dask scheduler answers there; the message starts with ``--scheduler ADDRESS:``.
    """
    try:
        probe_scheduler(address)
        from distributed import Client
        try:
            return Client(address, timeout=SCHEDULER_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as exc:
            raise SchedulerError(f"cannot connect a Dask client ({exc})") from None
    except SchedulerError as exc:
        raise SchedulerError(f"--scheduler {address}: {exc}") from None


#: Significant digits of the numbers a fingerprint (a sweep row's key, a worker's state) is made of.
KEY_DIGITS = 12


def _canon(obj):
    """``obj`` with every float rounded to :data:`KEY_DIGITS` significant digits, ``source`` fields left out.

    A key must not depend on where a file was read from (the same robot
    is installed at another path on a Dask worker, or imported from a
    source tree), nor on the last bits of a number (gains designed by
    another process, as a precaution).
    """
    if isinstance(obj, float):
        return float(f"{obj:.{KEY_DIGITS}g}")
    if isinstance(obj, dict):  # where a description came from is not what it says
        return {str(k): _canon(v) for k, v in obj.items() if k != "source"}
    if isinstance(obj, (list, tuple)):
        return [_canon(v) for v in obj]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return _canon(dataclasses.asdict(obj))
    return obj


def fingerprint(obj) -> str:
    """20 hex digits of SHA-256 over ``obj`` made canonical (floats to :data:`KEY_DIGITS` digits, no ``source``).

    Parameters
    ----------
    obj : dict, list, tuple, dataclass instance or scalar
        What to fingerprint (a sweep's rows and plan, a worker's robot).

    Returns
    -------
    str
    """
    return hashlib.sha256(json.dumps(_canon(obj), sort_keys=True, default=str).encode()).hexdigest()[:20]


def check_version(version: str, what: str) -> None:
    """RuntimeError unless the client's mmgen version is this worker's.

    Parameters
    ----------
    version : str
        The client's ``mmgen.__version__``.
    what : str
        Whose client, for the message ("sweep", "tuning").
    """
    if version != __version__:
        raise RuntimeError(f"this worker runs mmgen {__version__}, the {what}'s client {version}: install the same "
                           "version on every worker")


# What a worker process built, by key (under a lock: a Dask worker may run several threads).
_STATE: dict = {}
_STATE_LOCK = threading.Lock()


def worker_cached(key, build):
    """``build()``'s result, built once per process for ``key`` and kept for later tasks.

    Parameters
    ----------
    key : hashable
        What the state is of (a robot, its simulator's settings, the backend).
    build : callable
        Makes the state, called at most once per key and process.
    """
    with _STATE_LOCK:
        if key not in _STATE:
            _STATE[key] = build()
        return _STATE[key]
