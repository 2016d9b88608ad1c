"""Opening the LCM bus of the real-time rig, and saying how to fix it when it does not open.

Every process of the rig reads the same ``LCM_DEFAULT_URL`` (ttl=0 on one host, ttl=1 across a
lab's machines). Without it, the rig's id (``AIT_RIG_ID``, 0 unless set) picks the bus: rig N on
port 7667 + N, which no other rig's process hears, so that two rigs share a host (or, with ttl=1, a
network) without steering each other. A ``udpm`` URL gets a receive buffer large enough for RGB-D
frames unless it names one: without it LCM silently drops messages of hundreds of kilobytes.
"""

import os
import select
import time
from pathlib import Path

import lcm

RIG_ID_ENV = "AIT_RIG_ID"
MAX_RIG_ID = 999
_GROUP, _BASE_PORT = "239.255.76.67", 7667
RECV_BUF_BYTES = 4 * 1024 * 1024
MULTICAST_FIX = (
    "UDP multicast does not work on this host. Add a multicast route on loopback (as root):\n"
    "    ip link set lo multicast on\n"
    "    ip route add 224.0.0.0/4 dev lo\n"
    "or point LCM_DEFAULT_URL at another transport (memq:// works within one process only)."
)


class LcmUnavailable(RuntimeError):
    """The bus cannot be opened or does not carry messages; the message says how to fix it."""


def rig_id() -> int:
    """``$AIT_RIG_ID``: 0 when unset or empty."""
    text = os.environ.get(RIG_ID_ENV, "").strip()
    if not text:
        return 0
    if not text.isdecimal() or int(text) > MAX_RIG_ID:
        raise LcmUnavailable(f"{RIG_ID_ENV}={text!r}: expected a whole number from 0 to {MAX_RIG_ID} (each rig "
                             f"on a host or network its own)")
    return int(text)


def rig_url(rig: int) -> str:
    """The bus of rig ``rig`` when ``LCM_DEFAULT_URL`` does not name one."""
    return f"udpm://{_GROUP}:{_BASE_PORT + rig}?ttl=0"


def bus_url(url: str | None = None) -> str:
    """The URL to use: ``url``, else ``$LCM_DEFAULT_URL``, else the bus of the rig ``$AIT_RIG_ID``,
    with a large receive buffer added to ``udpm`` URLs that do not set one."""
    url = url or os.environ.get("LCM_DEFAULT_URL") or rig_url(rig_id())
    if url.startswith("udpm://") and "recv_buf_size=" not in url:
        url += ("&" if "?" in url else "?") + f"recv_buf_size={RECV_BUF_BYTES}"
    return url


def open_lcm(url: str | None = None) -> lcm.LCM:
    url = bus_url(url)
    try:
        return lcm.LCM(url)
    except RuntimeError as exc:
        fix = MULTICAST_FIX if url.startswith("udpm://") else "check the URL"
        raise LcmUnavailable(f"cannot open LCM at {url}: {exc}\n{fix}") from exc


def check_bus(url: str | None = None, timeout_s: float = 1.0) -> list[str]:
    """Opens the bus, sends a probe to itself and waits for it. Raises :class:`LcmUnavailable`
    if it cannot; returns warnings about settings that will lose messages later."""
    lc = open_lcm(url)
    channel = f"AIT_BUS_PROBE_{os.getpid()}"
    received = []
    subscription = lc.subscribe(channel, lambda _channel, data: received.append(data))
    try:
        lc.publish(channel, b"probe")
        deadline = time.monotonic() + timeout_s
        while not received and time.monotonic() < deadline:
            ready, _, _ = select.select([lc.fileno()], [], [], max(0.0, deadline - time.monotonic()))
            if ready:
                lc.handle()
    finally:
        lc.unsubscribe(subscription)
    if not received:
        raise LcmUnavailable(f"LCM at {bus_url(url)} opened, but a message sent to itself never "
                             f"arrived within {timeout_s} s.\n{MULTICAST_FIX}")
    return _buffer_warnings(bus_url(url))


def _buffer_warnings(url: str) -> list[str]:
    rmem_max = Path("/proc/sys/net/core/rmem_max")
    if not url.startswith("udpm://") or not rmem_max.exists():
        return []
    limit = int(rmem_max.read_text())
    if limit >= RECV_BUF_BYTES:
        return []
    return [f"net.core.rmem_max is {limit} bytes, below the {RECV_BUF_BYTES} that camera frames "
            f"need; large messages will be dropped. Fix (as root): "
            f"sysctl -w net.core.rmem_max={RECV_BUF_BYTES}"]
