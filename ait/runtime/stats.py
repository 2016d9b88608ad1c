"""Counters behind the HEARTBEAT: task timing, rejected messages, and a log that cannot flood."""

import logging
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ait import msgs

LOG_INTERVAL_US = 1_000_000


@dataclass
class TaskStats:
    """Timing of one periodic task; samples cover the interval since the last heartbeat."""

    name: str
    target_hz: float
    runs: int = 0
    overruns: int = 0
    lateness_s: list[float] = field(default_factory=list)
    duration_s: list[float] = field(default_factory=list)

    def record(self, lateness_s: float, duration_s: float | None) -> None:
        self.runs += 1
        self.lateness_s.append(lateness_s)
        if duration_s is not None:
            self.duration_s.append(duration_s)

    def report(self, interval_s: float) -> msgs.task_stats_t:
        """The interval's figures, then a fresh interval."""
        out = msgs.task_stats_t()
        out.name = self.name
        out.target_hz = self.target_hz
        out.achieved_hz = len(self.lateness_s) / interval_s if interval_s > 0 else 0.0
        out.lateness_p50_s, out.lateness_p99_s, out.lateness_max_s = _p50_p99_max(self.lateness_s)
        out.duration_p50_s, out.duration_p99_s, _ = _p50_p99_max(self.duration_s)
        out.runs = self.runs
        out.overruns = self.overruns
        self.lateness_s.clear()
        self.duration_s.clear()
        return out


@dataclass
class HandlerStats:
    """Compute time of one input handler since the last heartbeat: a service whose work is driven
    by a channel (the servo's 500 Hz step runs on WAM_STATE) has no periodic task to show it."""

    name: str
    duration_s: list[float] = field(default_factory=list)

    def report(self) -> dict[str, float]:
        """The interval's p50, p99 and max in ms, as heartbeat metrics, then a fresh interval."""
        p50, p99, longest = _p50_p99_max(self.duration_s)
        self.duration_s.clear()
        return {f"{self.name}_ms_p50": 1e3 * p50, f"{self.name}_ms_p99": 1e3 * p99,
                f"{self.name}_ms_max": 1e3 * longest}


def _p50_p99_max(samples: list[float]) -> tuple[float, float, float]:
    if not samples:
        return 0.0, 0.0, 0.0
    p50, p99 = np.percentile(samples, [50, 99])
    return float(p50), float(p99), float(max(samples))


class RejectCounts(Counter):
    """Messages dropped, by (channel, reason)."""

    def report(self) -> list[msgs.reject_count_t]:
        out = []
        for (channel, reason), count in sorted(self.items()):
            item = msgs.reject_count_t()
            item.channel, item.reason, item.count = channel, reason, count
            out.append(item)
        return out


class ThrottledLog:
    """At most one line per key per second of runtime-clock time, with the count it held back."""

    def __init__(self, log: logging.Logger):
        self._log = log
        self._last_us: dict[tuple, int] = {}
        self._held: Counter = Counter()

    def warning(self, key: tuple, now_us: int, message: str, exc_info: bool = False) -> None:
        last = self._last_us.get(key)
        if last is not None and now_us - last < LOG_INTERVAL_US:
            self._held[key] += 1
            return
        held = self._held.pop(key, 0)
        suffix = f" ({held} more since the last report)" if held else ""
        self._log.warning("%s%s", message, suffix, exc_info=exc_info)
        self._last_us[key] = now_us
