"""What the subject sees: the world as it was a visual delay ago.

Vision, recognition and the decision to correct take about 200 ms in people (FACTS.md, Willett et
al.): a BCI user steers on where the arm was, not where it is, which is much of why direct control
overshoots and hovers near a goal.
"""

from bisect import bisect_right
from typing import Generic, TypeVar

T = TypeVar("T")


class DelayLine(Generic[T]):
    """Timestamped samples in; the newest sample at or before a given time out.

    Samples older than ``keep_us`` behind the newest are forgotten, except the one still in force
    at that horizon, so a query up to ``keep_us`` back always has an answer once one has arrived.
    """

    def __init__(self, keep_us: int):
        self.keep_us = keep_us
        self._times: list[int] = []
        self._values: list[T] = []

    def push(self, utime: int, value: T) -> None:
        """Adds a sample; samples must come in time order (one out of order is refused)."""
        if self._times and utime < self._times[-1]:
            raise ValueError(f"sample at {utime} us is older than the newest, at {self._times[-1]} us")
        self._times.append(utime)
        self._values.append(value)
        in_force = bisect_right(self._times, utime - self.keep_us) - 1
        if in_force > len(self._times) // 2:  # trimming in halves keeps pushes O(1) on average
            del self._times[:in_force], self._values[:in_force]

    def at(self, utime: int) -> T | None:
        """The sample in force at ``utime``; None before the first sample."""
        index = bisect_right(self._times, utime) - 1
        return self._values[index] if index >= 0 else None
