"""The experimenter's marks from the keyboard, for runs on hardware (no SIM_TRUTH to judge from).

One line a mark: a key and, optionally, a note (``f pushed it off the table``). The keys name the
trial events; the reader is a thread that only queues stdin's lines, so the service takes them in
its own periodic task and the parsing stays a plain function.
"""

import queue
import sys
import threading
from dataclasses import dataclass
from typing import TextIO

from ait import msgs

E = msgs.trial_event_t
KEYS = {"g": E.EVENT_GRASP, "l": E.EVENT_LIFT, "d": E.EVENT_DROP, "r": E.EVENT_RELEASE,
        "t": E.EVENT_TRANSFER, "s": E.EVENT_SUCCESS, "f": E.EVENT_FAILURE}
HELP = "marks: g grasp, l lift, d drop, r release, t transfer, s success, f failure (a note may follow the key)"


@dataclass(frozen=True)
class Mark:
    key: str
    event: int  # trial_event_t.EVENT_*
    note: str


def mark_from_line(line: str) -> Mark | None:
    """The mark a line gives, or None (blank, or not a key)."""
    key, _, note = line.strip().partition(" ")
    key = key.lower()
    return Mark(key, KEYS[key], note.strip()) if key in KEYS else None


class LineReader:
    """Lines of ``stream`` (stdin) queued by a daemon thread; :meth:`lines` takes those waiting."""

    def __init__(self, stream: TextIO | None = None):
        self._lines: queue.SimpleQueue[str] = queue.SimpleQueue()
        self._stream = stream or sys.stdin
        self.thread = threading.Thread(target=self._read, name="trials-marks", daemon=True)
        self.thread.start()

    def lines(self) -> list[str]:
        out = []
        while not self._lines.empty():
            out.append(self._lines.get())
        return out

    def _read(self) -> None:
        try:
            for line in self._stream:
                self._lines.put(line)
        except (OSError, ValueError):  # no terminal (a daemon, a test's captured stdin): no marks
            return
