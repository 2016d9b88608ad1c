"""Hosting one service, the same way under both runners.

The host turns the bus's raw payloads into validated messages for the service's handlers, runs its
periodic tasks and publishes its heartbeat, counting everything that goes wrong. A runner owns the
transport and the clock: it calls the ``deliver`` of each of the :attr:`ServiceHost.subscriptions`
(or :meth:`ServiceHost.deliver`) for every payload on its channel and fires the
:attr:`ServiceHost.timers` on their deadlines.

A message's hop through the host is on the path of every round trip between services, so what it
needs per channel (codec, validation, handler, timing; the type and codec of each output) is
looked up once, when the host is made, not per message. Injected loss (:mod:`.loss`), when a rig
config asks for it, drops payloads before they reach the host.

A real-time host also refuses a message whose ``utime`` is further than ``utime_window_us`` from
its own clock: a stale or replayed message on the bus, or a publisher whose clock is off (another
machine without NTP); TASK, sent again with the utime it had, is exempt. In lockstep every service
shares one virtual clock, and a replay's messages carry the log's, so there is no window.

Every message goes out with the service's identity (``publisher``, ``publisher_id``: its name and
the id of this start). A hardware stream or the arm's commands (the contract's ``one_publisher_s``)
is taken from one publisher at a time: another's messages are refused as "second publisher", and
the service reports DEGRADED while they come, until the one it had has been silent that long (a
restarted or standby publisher then takes over).
"""

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ait import msgs
from ait.contract import channel as contract_channel
from ait.runtime.codecs import codec
from ait.runtime.loss import Loss
from ait.runtime.service import Input, Service
from ait.runtime.stats import HandlerStats, RejectCounts, TaskStats, ThrottledLog
from ait.validation import InvalidMessage, validator

HEARTBEAT_CHANNEL = "HEARTBEAT"
HEARTBEAT_PERIOD_US = 1_000_000
# a real-time message's utime is its publisher's clock at publication; a vision frame may wait half a
# second in its queue (QUEUE_SECONDS) behind a slow handler, clocks synchronised by NTP agree within ms
UTIME_WINDOW_US = 2_000_000
MIN_QUEUE = 30
QUEUE_SECONDS = 0.5


@dataclass(frozen=True)
class Timer:
    """Something a runner fires every ``period_us``: ``fire(now, dt_s, lateness_s)``; the runner
    adds the deadlines it had to skip to ``stats.overruns``."""

    name: str
    period_us: int
    fire: Callable[[int, float, float], None]
    stats: TaskStats


@dataclass(frozen=True)
class Subscription:
    channel: str
    queue: int
    deliver: Callable[[bytes, int], None]  # (payload, now): ServiceHost.deliver for this channel


class ServiceContext:
    """The service's view of its host (``self.ctx``): publish, randomness, log, heartbeat figures."""

    def __init__(self, host: "ServiceHost", rng: np.random.Generator, log: logging.Logger):
        self._host = host
        self.publish = host.publish  # publish(channel, msg): the host's own, one call less per message
        self.rng = rng
        self.log = log
        self.metrics: dict[str, float] = {}

    def set_state(self, state: int, detail: str = "") -> None:
        self._host.state, self._host.detail = state, detail

    def perf_counter(self) -> float:
        """Seconds on a monotonic wall clock, for a service to time its own work; always 0.0 in
        lockstep, whose output must not depend on the machine."""
        return time.perf_counter() if self._host.measures_wall_time else 0.0


class ServiceHost:
    def __init__(self, service_cls: type[Service], params, *, publish_bytes: Callable[[str, bytes], None],
                 rng: np.random.Generator, pid: int, measure_wall_time: bool, loss: Loss | None = None,
                 utime_window_us: int | None = None, start_id: int = 0):
        service_cls.check_declarations()
        self.name = service_cls.name
        self.log = logging.getLogger(f"ait.{self.name}")
        self._publish_bytes = publish_bytes
        self._pid = pid
        self.measures_wall_time = measure_wall_time
        self._outputs = {channel: _output(channel) for channel in service_cls.outputs}
        self._throttled = ThrottledLog(self.log)
        self.state, self.detail = msgs.heartbeat_t.STATE_STARTING, ""
        self.received = self.published = self.handler_errors = 0
        self._errors_at_last_heartbeat = 0
        self.rejects = RejectCounts()
        self.ctx = ServiceContext(self, rng, self.log)
        self.service = service_cls(params, self.ctx)
        self.handler_stats = {i.channel: HandlerStats(i.handler) for i in service_cls.inputs}
        periodic = [task.at_rate_of(params) for task in service_cls.periodic]
        self.task_stats = [TaskStats(p.method, p.hz) for p in periodic]
        self.timers = [
            *(Timer(p.method, p.period_us, self._task_runner(getattr(self.service, p.method), stats), stats)
              for p, stats in zip(periodic, self.task_stats)),
            Timer(HEARTBEAT_CHANNEL, HEARTBEAT_PERIOD_US, lambda now, dt, lateness: self.heartbeat(now),
                  TaskStats(HEARTBEAT_CHANNEL, 1e6 / HEARTBEAT_PERIOD_US)),
        ]
        self.utime_window_us = utime_window_us
        self.start_id = start_id
        self._one_publishers: list[_OnePublisher] = []  # one per channel taken from one publisher at a time
        # a service that receives none of the lossy channels reports no injected drops
        self.loss = loss if loss and any(i.channel in loss.fractions for i in service_cls.inputs) else None
        self.subscriptions = [Subscription(i.channel, _queue_length(i),
                                           self.loss.wrap(i.channel, self._deliverer(i)) if self.loss
                                           else self._deliverer(i))
                              for i in service_cls.inputs]
        self._deliverers = {sub.channel: sub.deliver for sub in self.subscriptions}
        self._started_us = self._last_heartbeat_us = None
        self._last_cpu_s = time.process_time()

    # --- called by runners -----------------------------------------------------------------

    def start(self, now: int) -> None:
        """Starts the service; a service that cannot start raises (its process exits, and the
        launcher's restart policy decides what next), unlike one whose handler fails later."""
        self._started_us = self._last_heartbeat_us = now
        self.service.start(now)
        if self.state == msgs.heartbeat_t.STATE_STARTING:
            self.state = msgs.heartbeat_t.STATE_RUNNING

    def stop(self, now: int) -> None:
        """Stops a started service; one never started (a rig closed before it ran) has nothing to stop."""
        if self._started_us is None:
            return
        self.state, self.detail = msgs.heartbeat_t.STATE_STOPPING, ""
        self._guarded(("stop",), now, self.service.stop, now)
        self.heartbeat(now)

    def deliver(self, channel: str, data: bytes, now: int) -> None:
        """Decode, validate and hand one payload to its handler; a bad one is dropped and counted."""
        self._deliverers[channel](data, now)

    def heartbeat(self, now: int) -> None:
        interval_s = (now - self._last_heartbeat_us) / 1e6
        self._last_heartbeat_us = now
        hb = msgs.heartbeat_t()
        hb.utime = now
        hb.name = self.name
        hb.pid = self._pid
        hb.state, hb.detail = self._reported_state()
        hb.uptime_s = (now - self._started_us) / 1e6
        hb.tasks = [stats.report(interval_s) for stats in self.task_stats]
        hb.num_tasks = len(hb.tasks)
        hb.messages_received = self.received
        hb.messages_published = self.published
        hb.handler_errors = self.handler_errors
        hb.rejects = self.rejects.report()
        hb.num_rejects = len(hb.rejects)
        metrics = dict(self.ctx.metrics)
        if self.loss:
            metrics["injected_drops"] = self.loss.dropped
        if self.measures_wall_time:  # lockstep heartbeats do not depend on the machine
            for stats in self.handler_stats.values():
                metrics.update(stats.report())
            metrics["cpu_share"] = self._cpu_share(interval_s)
        hb.metric_names = list(metrics)
        hb.metric_values = [float(v) for v in metrics.values()]
        hb.num_metrics = len(hb.metric_names)
        self._send(HEARTBEAT_CHANNEL, hb)

    def _cpu_share(self, interval_s: float) -> float:
        """The process's CPU time over the window, as a share of one core (1.0: a core busy)."""
        cpu_s = time.process_time()
        share = (cpu_s - self._last_cpu_s) / interval_s if interval_s > 0 else 0.0
        self._last_cpu_s = cpu_s
        return share

    # --- used by the service through its context ---------------------------------------------

    def publish(self, channel: str, msg) -> None:
        try:
            expected, check, encode = self._outputs[channel]
        except KeyError:
            raise ValueError(f"{self.name} publishes on {channel!r}, which it does not declare in outputs") from None
        if type(msg) is not expected:
            raise TypeError(f"{channel} carries {expected.__name__}, not {type(msg).__name__}")
        msg.publisher, msg.publisher_id = self.name, self.start_id
        check(msg)
        self._publish_bytes(channel, encode(msg))
        self.published += 1

    # --- internals ------------------------------------------------------------------------------

    def _send(self, channel: str, msg) -> None:
        msg.publisher, msg.publisher_id = self.name, self.start_id
        self._publish_bytes(channel, codec(type(msg)).encode(msg))
        self.published += 1

    def _task_runner(self, method: Callable, stats: TaskStats) -> Callable[[int, float, float], None]:
        def run(now: int, dt: float, lateness_s: float) -> None:
            started = time.perf_counter() if self.measures_wall_time else 0.0
            self._guarded(("task", stats.name), now, method, now, dt)
            stats.record(lateness_s, time.perf_counter() - started if self.measures_wall_time else None)
        return run

    def _deliverer(self, item: Input) -> Callable[[bytes, int], None]:
        """:meth:`deliver` for one input, with its codec, validation, handler and timing bound."""
        channel, handler = item.channel, getattr(self.service, item.handler)
        msg_type = contract_channel(channel).type
        decode, check, fingerprint = codec(msg_type).decode, validator(msg_type), msg_type._get_packed_fingerprint()
        timed, durations, key = self.measures_wall_time, self.handler_stats[channel].duration_s, ("handler", channel)
        perf_counter = time.perf_counter
        window = self.utime_window_us if contract_channel(channel).fresh_utime else None
        one_publisher = None
        if (release_s := contract_channel(channel).one_publisher_s) is not None:
            one_publisher = _OnePublisher(channel, round(release_s * 1e6), self._took_over)
            self._one_publishers.append(one_publisher)

        def deliver(data: bytes, now: int) -> None:
            self.received += 1
            msg = decode(data)
            if msg is None:
                reason = "wrong fingerprint" if data[:8] != fingerprint else "truncated or malformed"
                return self._reject(channel, reason, now)
            try:
                check(msg)
            except InvalidMessage as exc:
                return self._reject(channel, exc.reason, now)
            if window is not None and not -window <= msg.utime - now <= window:
                return self._reject(channel, "utime far from the clock", now)
            if one_publisher is not None and not one_publisher.takes(msg, now):
                return self._reject(channel, "second publisher", now)
            started = perf_counter() if timed else 0.0
            try:  # _guarded, inline: one call less per message
                handler(msg, now)
            except Exception as exc:
                self._raised(key, now, exc)
            if timed:
                durations.append(perf_counter() - started)

        return deliver

    def _guarded(self, key: tuple, now: int, fn: Callable, *args) -> None:
        """Runs service code; an exception is counted and logged, and the service goes on."""
        try:
            fn(*args)
        except Exception as exc:
            self._raised(key, now, exc)

    def _raised(self, key: tuple, now: int, exc: Exception) -> None:
        self.handler_errors += 1
        self._throttled.warning(key, now, f"{self.name}: {' '.join(key)} raised {exc!r}", exc_info=True)

    def _reject(self, channel: str, reason: str, now: int) -> None:
        self.rejects[channel, reason] += 1
        self._throttled.warning(("reject", channel, reason), now,
                                f"{self.name}: dropped a message on {channel}: {reason}")

    def _reported_state(self) -> tuple[int, str]:
        new_errors = self.handler_errors - self._errors_at_last_heartbeat
        self._errors_at_last_heartbeat = self.handler_errors
        seconds = {lock.channel: lock.refused_since_reported() for lock in self._one_publishers}
        seconds = {channel: count for channel, count in sorted(seconds.items()) if count}
        if self.state != msgs.heartbeat_t.STATE_RUNNING or not (new_errors or seconds):
            return self.state, self.detail
        problems = [f"{new_errors} handler errors since the last heartbeat"] if new_errors else []
        problems += [f"a second publisher on {channel}: {count} refused since the last heartbeat"
                     for channel, count in seconds.items()]
        return msgs.heartbeat_t.STATE_DEGRADED, "; ".join(problems)

    def _took_over(self, channel: str, source: tuple[str, int], now: int) -> None:
        self._throttled.warning(("publisher", channel), now,
                                f"{self.name}: {channel} now from {source[0] or 'no service'} (start {source[1]})")


class _OnePublisher:
    """The publisher a host takes one channel from: the first heard, then another only once the one
    it had has been silent for ``release_us`` (``took_over(channel, source, now)`` is told)."""

    def __init__(self, channel: str, release_us: int, took_over: Callable[[str, tuple[str, int], int], None]):
        self.channel, self.release_us, self._took_over = channel, release_us, took_over
        self.source: tuple[str, int] | None = None
        self.heard_us = 0
        self.refused = self._reported = 0

    def takes(self, msg, now: int) -> bool:
        source = (msg.publisher, msg.publisher_id)
        if source != self.source:
            if self.source is not None and now - self.heard_us <= self.release_us:
                self.refused += 1
                return False
            if self.source is not None:
                self._took_over(self.channel, source, now)
            self.source = source
        self.heard_us = now
        return True

    def refused_since_reported(self) -> int:
        count, self._reported = self.refused - self._reported, self.refused
        return count


def _output(channel: str) -> tuple[type, Callable[[object], None], Callable[[object], bytes]]:
    """(type, validation, encoder) of what an output channel carries."""
    msg_type = contract_channel(channel).type
    return msg_type, validator(msg_type), codec(msg_type).encode


def _queue_length(item: Input) -> int:
    if item.queue is not None:
        return item.queue
    rate = contract_channel(item.channel).rate_hz or 0.0
    return max(MIN_QUEUE, int(rate * QUEUE_SECONDS))
