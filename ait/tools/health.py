"""``ait health NAME``: is a service up, judged by its heartbeat; the compose healthcheck.

Every service sends a heartbeat, so one check serves them all, and it proves what matters to the
rig: the service runs and its messages reach the bus.
"""

import sys
import time
from collections.abc import Callable, Iterable

from ait.msgs import heartbeat_t
from ait.runtime.transport import LcmUnavailable, bus_url, open_lcm

STATES = {heartbeat_t.STATE_STARTING: "starting", heartbeat_t.STATE_RUNNING: "running",
          heartbeat_t.STATE_DEGRADED: "degraded", heartbeat_t.STATE_STOPPING: "stopping"}
HEALTHY_STATES = (heartbeat_t.STATE_RUNNING, heartbeat_t.STATE_DEGRADED)


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("health", help="exit 0 once NAME's heartbeat says it is running "
                                                  "(the compose healthcheck)")
    parser.add_argument("name", help="service name, as its heartbeat gives it")
    parser.add_argument("--timeout-s", type=float, default=5.0,
                        help="s to wait for a heartbeat that says running (default 5; they come at 1 Hz)")
    parser.add_argument("--url", help="LCM URL (default: $LCM_DEFAULT_URL, else the rig's)")
    parser.set_defaults(func=health_command)


def health_command(args) -> int:
    try:
        heartbeat = latest_heartbeat(args.name, args.timeout_s, args.url)
    except LcmUnavailable as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    if heartbeat is None:
        print(f"unhealthy: no heartbeat from {args.name} within {args.timeout_s:g} s on "
              f"{bus_url(args.url)}; is it running, on this LCM URL?", file=sys.stderr)
        return 1
    if heartbeat.state not in HEALTHY_STATES:
        print(f"unhealthy: {describe(heartbeat)}", file=sys.stderr)
        return 1
    if heartbeat.state == heartbeat_t.STATE_DEGRADED:
        print(f"warning: {describe(heartbeat)}")
    else:
        print(describe(heartbeat))
    return 0


def latest_heartbeat(name: str, timeout_s: float, url: str | None = None) -> heartbeat_t | None:
    """The first heartbeat from ``name`` in a healthy state, else the last one that came within
    ``timeout_s`` (None if none did)."""
    lc = open_lcm(url)
    heard: list[heartbeat_t] = []

    def on_heartbeat(_channel, data):
        try:
            heartbeat = heartbeat_t.decode(data)
        except ValueError:  # built from another heartbeat_t definition: not one to judge by
            return
        if heartbeat.name == name:
            heard.append(heartbeat)

    subscription = lc.subscribe("HEARTBEAT", on_heartbeat)
    deadline = time.monotonic() + timeout_s
    try:
        while not (heard and heard[-1].state in HEALTHY_STATES) and time.monotonic() < deadline:
            lc.handle_timeout(max(1, round((deadline - time.monotonic()) * 1000)))
    finally:
        lc.unsubscribe(subscription)
    return heard[-1] if heard else None


def wait_until_running(names: Iterable[str], timeout_s: float, url: str | None = None,
                       alive: Callable[[], bool] = lambda: True) -> None:
    """Returns once every service of ``names`` has sent a healthy heartbeat; raises RuntimeError,
    naming those that have not, after ``timeout_s`` or as soon as ``alive()`` is false (the
    launcher of the services has exited)."""
    waiting = set(names)
    lc = open_lcm(url)

    def on_heartbeat(_channel, data):
        try:
            heartbeat = heartbeat_t.decode(data)
        except ValueError:
            return
        if heartbeat.state in HEALTHY_STATES:
            waiting.discard(heartbeat.name)

    subscription = lc.subscribe("HEARTBEAT", on_heartbeat)
    deadline = time.monotonic() + timeout_s
    try:
        while waiting:
            if not alive():
                raise RuntimeError(f"the rig exited before {', '.join(sorted(waiting))} ran")
            if time.monotonic() > deadline:
                raise RuntimeError(f"{', '.join(sorted(waiting))} not running within {timeout_s:g} s")
            lc.handle_timeout(200)
    finally:
        lc.unsubscribe(subscription)


def describe(heartbeat: heartbeat_t) -> str:
    state = STATES.get(heartbeat.state, f"in unknown state {heartbeat.state}")
    detail = f": {heartbeat.detail}" if heartbeat.detail else ""
    return f"{heartbeat.name} (pid {heartbeat.pid}, up {heartbeat.uptime_s:.0f} s) is {state}{detail}"
