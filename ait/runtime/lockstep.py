"""The lockstep runner: any set of services in one process, on one in-memory LCM bus, on a virtual
clock, as fast as the computation allows.

Time is an integer count of microseconds. Timers fire in time order (ties: services in the order
they were added, tasks in the order they were declared, the heartbeat last); every message is
delivered, in publication order, before the clock moves on, so a message published at virtual time
t is handled at t. With the same seed and inputs, two runs publish the same bytes at the same times.
"""

import heapq
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import lcm
import numpy as np

from ait.runtime.host import ServiceHost, Timer
from ait.runtime.loss import Loss, loss_rng
from ait.runtime.service import Service

# 2026-01-01T00:00:00Z: virtual time starts at a plausible wall-clock utime, so logs look familiar
# and no message of the run has utime 0 (which the contract uses for "none").
DEFAULT_START_UTIME = 1_767_225_600_000_000


def service_rng(seed: int, service_name: str) -> np.random.Generator:
    """One independent stream per service, the same for a given seed whatever else runs beside it."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(zlib.crc32(service_name.encode()),)))


START_ID_KEY = 0x5EED1D  # the start ids' own branch of a seed, beside the services' streams


def seeded_start_id(seed: int, service_name: str) -> int:
    """A service's start id in a lockstep rig of ``seed``: the same in every run, so its messages are."""
    state = np.random.SeedSequence(seed, spawn_key=(zlib.crc32(service_name.encode()), START_ID_KEY))
    return int(state.generate_state(1, np.uint64)[0] >> 1)  # an int64_t's range


@dataclass(order=True)
class _Due:
    deadline_us: int
    order: int
    timer: Timer
    host: ServiceHost


class Lockstep:
    """``add`` services, ``start``, then ``run_for`` / ``run_until``; ``publish`` and ``tap`` let a
    test or batch script talk to the services through the same bus."""

    def __init__(self, seed: int = 0, start_utime: int = DEFAULT_START_UTIME, record: Path | None = None,
                 loss: Mapping[str, float] | None = None, start_ids: Mapping[str, int] | None = None):
        self.seed = seed
        self.loss = dict(loss or {})  # channel: fraction each receiving service loses (ait.runtime.loss)
        self.start_ids = dict(start_ids or {})  # service: start id, where not the seed's (a replay: the log's)
        self.now = start_utime
        self._lc = lcm.LCM("memq://")
        self._hosts: list[ServiceHost] = []
        self._subscriptions: dict[str, list] = {}  # per service: its LCM subscriptions
        self._queue: list[_Due] = []
        self._started = self._closed = False
        self._log = lcm.EventLog(str(record), "w", overwrite=True) if record else None
        if self._log:
            self.tap(".*", lambda channel, data, now: self._log.write_event(now, channel, data))

    @property
    def hosts(self) -> list[ServiceHost]:
        return list(self._hosts)

    def add(self, service_cls: type[Service], params=None) -> Service:
        """Hosts a service; returns the service object, for tests that look inside."""
        if self._started:
            raise RuntimeError("add every service before start()")
        host = ServiceHost(service_cls, params if params is not None else service_cls.Params(),
                           publish_bytes=self._lc.publish, rng=service_rng(self.seed, service_cls.name),
                           pid=0, measure_wall_time=False,
                           loss=Loss(self.loss, loss_rng(self.seed, service_cls.name)) if self.loss else None,
                           start_id=self.start_ids.get(service_cls.name, seeded_start_id(self.seed, service_cls.name)))
        self._subscriptions[host.name] = [self._lc.subscribe(sub.channel, self._deliverer(host))
                                          for sub in host.subscriptions]
        self._hosts.append(host)
        return host.service

    def kill(self, name: str) -> None:
        """Ends a service as SIGKILL would, mid-run: it is not stopped, it just hears and does
        nothing more (``ait rig chaos``'s kills, in lockstep)."""
        host = self._host(name)
        for subscription in self._subscriptions.pop(name):
            self._lc.unsubscribe(subscription)
        self._hosts.remove(host)
        self._queue = [due for due in self._queue if due.host is not host]
        heapq.heapify(self._queue)

    def service(self, name: str) -> Service:
        """The hosted service called ``name``, for tests and tools that look inside."""
        return self._host(name).service

    def _host(self, name: str) -> ServiceHost:
        for host in self._hosts:
            if host.name == name:
                return host
        raise KeyError(f"no service {name!r} in this rig; it has {', '.join(h.name for h in self._hosts)}")

    def publish(self, channel: str, msg_or_bytes) -> None:
        """Puts a message on the bus as an outside publisher would; delivered before time moves."""
        data = msg_or_bytes if isinstance(msg_or_bytes, bytes) else msg_or_bytes.encode()
        self._lc.publish(channel, data)
        if self._started:
            self._drain()

    def tap(self, channel_regex: str, callback: Callable[[str, bytes, int], None]) -> None:
        """Calls ``callback(channel, data, now)`` for every payload on matching channels."""
        self._lc.subscribe(channel_regex, lambda channel, data: callback(channel, data, self.now))

    def start(self) -> None:
        """Starts every service, then delivers what was published before or while they started."""
        self._started = True
        for host in self._hosts:
            host.start(self.now)
        order = 0
        for host in self._hosts:
            for timer in host.timers:
                heapq.heappush(self._queue, _Due(self.now, order, timer, host))
                order += 1
        self._drain()

    def run_until(self, end_utime: int, stop_when: Callable[[], bool] | None = None) -> None:
        """Fires every timer due before ``end_utime`` (or until ``stop_when()`` holds after a
        step), then sets the clock to ``end_utime``."""
        if not self._started:
            self.start()
        queue = self._queue
        while queue and queue[0].deadline_us < end_utime:
            due = queue[0]
            self.now = due.deadline_us
            due.timer.fire(self.now, due.timer.period_us / 1e6, 0.0)
            self._drain()
            due.deadline_us += due.timer.period_us
            heapq.heapreplace(queue, due)
            if stop_when is not None and stop_when():
                return
        self.now = end_utime

    def run_for(self, seconds: float, stop_when: Callable[[], bool] | None = None) -> None:
        self.run_until(self.now + round(seconds * 1e6), stop_when)

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        for host in self._hosts:
            host.stop(self.now)
        self._drain()
        if self._log:
            self._log.close()
            self._log = None

    def __enter__(self) -> "Lockstep":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _deliverer(self, host: ServiceHost) -> Callable[[str, bytes], None]:
        return lambda channel, data: host.deliver(channel, data, self.now)

    def _drain(self) -> None:
        handle = self._lc.handle_timeout
        while handle(0) > 0:
            pass
