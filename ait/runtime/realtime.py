"""The real-time runner: one service in its own process, on the LCM bus, on the wall clock.

Periodic tasks run on absolute deadlines (start + k * period), so lateness never accumulates; a
run that starts late is measured, and deadlines that passed entirely while a run was going are
skipped and counted as overruns rather than fired in a burst. Messages are handled on the same
thread, so a service never sees two calls at once: what has arrived is handled before each task
runs (for 2 ms at most, then the task), also when the loop is behind and its tasks run back to back
(an emulator step must see the command that came during the last one), and as it arrives while the
loop waits for a deadline.
SIGINT and SIGTERM stop the loop within one wait (5 ms at most); the service's ``stop`` runs and a
last heartbeat says STOPPING.

Once the service has started, what its process holds (modules, models, compiled code: about
120,000 objects for the servo) is frozen out of the garbage collector, whose full collections
scanned it all and stopped a 500 Hz loop for up to 60 ms; the longest pause since is in the
heartbeat (``gc_pause_max_ms``).
"""

import ctypes
import gc
import heapq
import os
import select
import signal
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ait.runtime.host import UTIME_WINDOW_US, ServiceHost, Timer
from ait.runtime.lockstep import service_rng
from ait.runtime.loss import Loss, loss_rng
from ait.runtime.scheduling import lower_priority, raise_priority
from ait.runtime.service import Service
from ait.runtime.transport import open_lcm

_PR_SET_TIMERSLACK = 29
_TIMER_SLACK_NS = 1_000
# Linux lets a wait wake up to 0.1 % of its timeout late (1 ms for a 1 s wait): waiting in short
# slices keeps every deadline within a few microseconds of its time.
_MAX_WAIT_MS = 5
# how long messages are handled at most before a due task runs: a flood on the bus, or a handler
# slower than its messages come (perception's frames on a loaded machine), delays tasks (the
# heartbeat among them) by this and one handler's run, never starves them
_MAX_DRAIN_NS = 2_000_000


def wall_utime() -> int:
    return time.time_ns() // 1000


@dataclass(order=True)
class _Due:
    deadline_ns: int  # time.monotonic_ns() scale
    order: int
    timer: Timer
    last_start_ns: int | None = None


def run_realtime(service_cls: type[Service], params, *, url: str | None = None,
                 seed: int | None = None, loss: Mapping[str, float] | None = None,
                 utime_window_us: int | None = UTIME_WINDOW_US) -> int:
    """Runs the service until SIGINT or SIGTERM; returns the process exit code. With a ``seed``, the
    service draws the same stream as in a lockstep rig of that seed; ``loss``: the fraction of each
    channel's messages to drop on arrival (:mod:`ait.runtime.loss`); ``utime_window_us``: how far from
    the clock a message's utime may be (None: any, for a log played in)."""
    lc = open_lcm(url)
    rng = np.random.default_rng() if seed is None else service_rng(seed, service_cls.name)
    host = ServiceHost(service_cls, params, publish_bytes=lc.publish, rng=rng, pid=os.getpid(), measure_wall_time=True,
                       loss=Loss(loss, loss_rng(seed, service_cls.name)) if loss else None,
                       utime_window_us=utime_window_us, start_id=int.from_bytes(os.urandom(8), "big") >> 1)
    _tighten_timer_slack()
    # before the first subscription starts LCM's receive thread, which inherits the priority: a
    # loop's messages must not wait for a thread that every other process can run before
    scheduling = (raise_priority(service_cls.realtime_priority) if service_cls.realtime_priority
                  else lower_priority() if service_cls.background else None)
    for sub in host.subscriptions:
        lc.subscribe(sub.channel, lambda channel, data, deliver=sub.deliver: deliver(data, wall_utime())
                     ).set_queue_capacity(sub.queue)
    stop = _StopOnSignal()
    host.start(wall_utime())
    _watch_garbage_collection(host.ctx.metrics)
    if scheduling is not None:
        host.log.info("%s: %s", service_cls.name, scheduling.describe())
        host.ctx.metrics.update(scheduling.metrics)
    start = time.monotonic_ns()
    queue = [_Due(start, order, timer) for order, timer in enumerate(host.timers)]
    heapq.heapify(queue)
    poller = select.poll()
    poller.register(lc.fileno(), select.POLLIN)
    # bound once: every message's hop goes through this loop
    bus, nothing, poll, handle, clock = [lc.fileno()], [], poller.poll, lc.handle, time.monotonic_ns
    while not stop.requested:
        due = queue[0]
        wait_ns = due.deadline_ns - clock()
        if wait_ns > 0:
            # poll() waits at less cost than select(), but in whole ms: the last ms before a deadline
            # is select()'s, to the us
            if (poll(min(wait_ns // 1_000_000, _MAX_WAIT_MS)) if wait_ns >= 1_000_000
                    else select.select(bus, nothing, nothing, wait_ns / 1e9)[0]):
                handle()  # a message is waiting: this does not block
            continue
        _drain(handle, poll, clock)
        _fire(due)
        heapq.heapreplace(queue, due)
    host.stop(wall_utime())
    return 0


def _watch_garbage_collection(metrics: dict[str, float]) -> None:
    """Freezes what the process holds now, and keeps the longest collection pause in ``metrics``."""
    gc.freeze()
    metrics.update(gc_frozen=float(gc.get_freeze_count()), gc_pause_max_ms=0.0)
    started = [0.0]

    def timed(phase: str, info: dict) -> None:
        if phase == "start":
            started[0] = time.perf_counter()
        else:
            metrics["gc_pause_max_ms"] = max(metrics["gc_pause_max_ms"], (time.perf_counter() - started[0]) * 1e3)

    gc.callbacks.append(timed)


def _drain(handle: Callable[[], None], poll: Callable[[int], list], clock: Callable[[], int]) -> None:
    """Handles the messages waiting on the bus, for up to ``_MAX_DRAIN_NS``, without blocking."""
    until_ns = clock() + _MAX_DRAIN_NS
    while poll(0):
        handle()  # a message is waiting: this does not block
        if clock() >= until_ns:
            return


def _fire(due: _Due) -> None:
    started = time.monotonic_ns()
    period_ns = due.timer.period_us * 1000
    dt_s = (started - due.last_start_ns) / 1e9 if due.last_start_ns is not None else period_ns / 1e9
    due.timer.fire(wall_utime(), dt_s, (started - due.deadline_ns) / 1e9)
    due.last_start_ns = started
    due.deadline_ns += period_ns
    missed = (time.monotonic_ns() - due.deadline_ns) // period_ns
    if missed > 0:
        due.deadline_ns += missed * period_ns
        due.timer.stats.overruns += missed


class _StopOnSignal:
    """Turns SIGINT / SIGTERM into a flag, which the loop sees within one wait: Python runs the
    handler when the signal interrupts the wait, then waits out the rest of it."""

    def __init__(self):
        self.requested = False
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._request)

    def _request(self, signum, frame) -> None:
        self.requested = True


def _tighten_timer_slack() -> None:
    """Linux delays timer wake-ups by up to 50 us by default; a 500 Hz loop wants them on time."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None).prctl(_PR_SET_TIMERSLACK, _TIMER_SLACK_NS, 0, 0, 0)
        except (OSError, AttributeError):
            pass
