"""An ongoing problem of a service (bins refused, frames skipped), reported once per change."""

from ait import msgs


class Trouble:
    """The heartbeat says DEGRADED with the reason while the problem lasts, and one log line marks
    each change: a flood of bad input must not flood the log."""

    def __init__(self, ctx, service: str, doing: str, recovered: str):
        self._ctx, self._service, self._doing, self._recovered = ctx, service, doing, recovered
        self.key = ""  # "" while all is well

    def report(self, reason: str, key: str | None = None) -> None:
        """``reason`` ("" when the problem is over); ``key``, if given, tells reasons apart (a
        reason with other numbers in it may be the same problem)."""
        key = reason if key is None else key
        if key == self.key:
            return
        self.key = key
        if key:
            self._ctx.log.warning("%s: %s: %s", self._service, self._doing, reason)
            self._ctx.set_state(msgs.heartbeat_t.STATE_DEGRADED, f"{self._doing}: {reason}")
        else:
            self._ctx.log.info("%s: %s", self._service, self._recovered)
            self._ctx.set_state(msgs.heartbeat_t.STATE_RUNNING)
