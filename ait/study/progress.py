"""A one-line progress bar on stderr: a study of many trials runs for minutes, silently otherwise."""

import sys
import time


class Progress:
    """``update(done, note)`` redraws ``[####....] done/total note  wall``; ``close()`` ends the line.
    Into a file or a pipe (a CI log) it writes a line per finished trial instead of redrawing."""

    def __init__(self, total: int, stream=None, width: int = 24):
        self.total, self.stream, self.width = max(total, 1), stream or sys.stderr, width
        self.started = time.perf_counter()
        self.redraws = self.stream.isatty()
        self.done = 0

    def update(self, done: float, note: str = "") -> None:
        if not self.redraws and int(done) == self.done:
            return
        self.done = int(done)
        filled = round(self.width * min(done / self.total, 1.0))
        wall_s = time.perf_counter() - self.started
        line = f"[{'#' * filled}{'.' * (self.width - filled)}] {done:.0f}/{self.total} trials {note}  {wall_s:.0f} s"
        self.stream.write(f"\r{line}\x1b[K" if self.redraws else f"{line}\n")
        self.stream.flush()

    def close(self) -> None:
        if self.redraws:
            self.stream.write("\n")
            self.stream.flush()
