"""Opening the LCM bus of the real-time rig, and saying how to fix it when it does not open.

Every process of the rig reads the same ``LCM_DEFAULT_URL`` (ttl=0 on one host, ttl=1 across a
lab's machines). A ``udpm`` URL gets a receive buffer large enough for RGB-D frames unless it names
one: without it LCM silently drops messages of hundreds of kilobytes.
"""

import os
import select
import time
from pathlib import Path

import lcm

DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"
RECV_BUF_BYTES = 4 * 1024 * 1024
MULTICAST_FIX = (
    "UDP multicast does not work on this host. Add a multicast route on loopback (as root):\n"
    "    ip link set lo multicast on\n"
    "    ip route add 224.0.0.0/4 dev lo\n"
    "or point LCM_DEFAULT_URL at another transport (memq:// works within one process only)."
)


class LcmUnavailable(RuntimeError):
    """The bus cannot be opened or does not carry messages; the message says how to fix it."""


def bus_url(url: str | None = None) -> str:
    """The URL to use: ``url``, else ``$LCM_DEFAULT_URL``, else the rig's default, with a large
    receive buffer added to ``udpm`` URLs that do not set one."""
    url = url or os.environ.get("LCM_DEFAULT_URL") or DEFAULT_URL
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
