"""Services that the runtime benchmarks run with ``ait run bench_services:NAME`` (PYTHONPATH=scripts);
the echo they talk to is the tests' ``Ponger``."""

import numpy as np

from ait import msgs
from ait.runtime import Input, Periodic, Service

TRIPS = 2000  # per round of the round-trip benchmark
RESULT = "round trips (us):"  # what starts RoundTrips' log line of figures


def _command(now: int) -> msgs.user_command_t:
    cmd = msgs.user_command_t()
    cmd.utime = now
    cmd.source = "bench"
    return cmd


class RoundTrips(Service):
    """Sends the next command as soon as the previous one is answered (by ``Ponger``, which
    answers with the command's utime as the cause), TRIPS times, and logs the round-trip
    percentiles (runtime-clock microseconds): the benchmark reads them from the log rather than
    the heartbeat, so that no third process listens on the bus while the trips run (every
    listener's receive thread wakes for every datagram, which slows the trips)."""

    name = "bench_round_trips"
    inputs = (Input("SERVO_TARGET", "on_answer"),)
    outputs = ("USER_COMMAND",)
    periodic = (Periodic("kick", hz=10.0),)

    def __init__(self, params, ctx):
        super().__init__(params, ctx)
        self.trips_us: list[int] = []
        self.sent_at: int | None = None

    def kick(self, now, dt):
        """Starts the chain, and restarts it if a message was lost."""
        if len(self.trips_us) < TRIPS and (self.sent_at is None or now - self.sent_at > 100_000):
            self._send(now)

    def on_answer(self, msg, now):
        if msg.cause_utime != self.sent_at:
            return
        self.trips_us.append(now - msg.cause_utime)
        if len(self.trips_us) < TRIPS:
            self._send(now)
        else:
            p50, p99 = np.percentile(self.trips_us, [50, 99])
            self.ctx.log.info("%s p50 %.1f p99 %.1f max %d", RESULT, p50, p99, max(self.trips_us))

    def _send(self, now):
        self.sent_at = now
        self.ctx.publish("USER_COMMAND", _command(now))


class Tick(Service):
    """A 500 Hz task that does nothing: what is left is the runtime's own timing."""

    name = "bench_tick"
    periodic = (Periodic("tick", hz=500.0),)

    def tick(self, now, dt):
        pass


class EmptySchedule(Service):
    """500 Hz and 30 ms (33 Hz) tasks that do nothing, for the lockstep speed."""

    name = "bench_schedule"
    periodic = (Periodic("servo", hz=500.0), Periodic("bins", hz=1e6 / 30000))

    def servo(self, now, dt):
        pass

    def bins(self, now, dt):
        pass
