"""Messages lost between the services and a log of the bus: each service's own count of what it
published (``messages_published`` in its heartbeats) against what the log holds from it.

Between two of a service's heartbeats the count grows by what it published from the first one on
(the first included: a heartbeat counts what was sent before it), and one publisher's messages reach
a listener in the order they were sent, so the log's share is what it holds from the service from
the first of those heartbeats up to the second. A channel is the service's that declares it among
its outputs; a channel two running services publish cannot say whose a message was, and is left
out with both services. A service that restarts (another pid) starts its count again; its lives
add up.
"""

from collections import Counter
from dataclasses import dataclass

from ait import msgs


@dataclass
class _Count:
    pid: int = 0
    first_published: int | None = None  # this life's first heartbeat's count
    published: int = 0  # from the first heartbeat to the last, over every life
    logged: int = 0  # what the log holds since this life's first heartbeat
    logged_before_last: int = 0  # up to the last heartbeat, over every life
    earlier_lives: tuple[int, int] = (0, 0)  # (published, logged) of the lives before this one


class Losses:
    """Fed every message of a log in order (:meth:`add`); :meth:`figures` per service."""

    def __init__(self, outputs: dict[str, tuple[str, ...]]):
        """``outputs``: each running service's output channels."""
        owners = Counter(channel for channels in outputs.values() for channel in channels)
        self._owner = {channel: name for name, channels in outputs.items() for channel in channels
                       if owners[channel] == 1 and channel != "HEARTBEAT"}
        shared = {channel for channel, n in owners.items() if n > 1 and channel != "HEARTBEAT"}
        self.uncounted = sorted(name for name, channels in outputs.items() if shared & set(channels))
        self._counts = {name: _Count() for name in outputs if name not in self.uncounted}

    def add(self, channel: str, data: bytes) -> None:
        if channel == "HEARTBEAT":
            beat = msgs.heartbeat_t.decode(data)
            count = self._counts.get(beat.name)
            if count is None:
                return
            if beat.pid != count.pid:  # a new life: what the last one sent stays counted
                count.earlier_lives = (count.published, count.logged_before_last)
                count.pid, count.first_published, count.logged = beat.pid, beat.messages_published, 0
            else:
                count.published = count.earlier_lives[0] + beat.messages_published - count.first_published
                count.logged_before_last = count.earlier_lives[1] + count.logged
            count.logged += 1
        elif (name := self._owner.get(channel)) in self._counts:
            count = self._counts[name]
            if count.first_published is not None:
                count.logged += 1

    def figures(self) -> dict[str, tuple[int, int]]:
        """Per service heard twice: (published, of which the log holds) between its first and last
        heartbeat."""
        return {name: (count.published, count.logged_before_last) for name, count in sorted(self._counts.items())
                if count.published}
