"""A one-line progress bar on stderr: a study of many trials runs for minutes, silently otherwise."""

import sys
import time


class Progress:
    """``update(done, note)`` redraws ``[####....] done/total note  wall``; ``close()`` ends the line."""

    def __init__(self, total: int, stream=None, width: int = 24):
        self.total, self.stream, self.width = max(total, 1), stream or sys.stderr, width
        self.started = time.perf_counter()

    def update(self, done: float, note: str = "") -> None:
        filled = round(self.width * min(done / self.total, 1.0))
        wall_s = time.perf_counter() - self.started
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {done:.0f}/{self.total} trials "
                          f"{note}  {wall_s:.0f} s\x1b[K")
        self.stream.flush()

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()
