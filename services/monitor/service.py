"""The monitor: watches every service's HEARTBEAT and says when the rig is not whole.

It logs each change (a service appears, falls silent, degrades, recovers) once, and reports the
rig's state in its own heartbeat: DEGRADED with the list of problems, so one healthcheck on the
monitor covers the rig. Its metric ``rig_cpu_share`` adds up the CPU share (of one core) that the
other services' heartbeats report: the rig's load, watched from one place.

It takes heartbeats only from the registered services' names (and those it is told to expect): any
process on the bus can publish a heartbeat, and one under another name (``intruder``; validation
refuses names that are not service-shaped) is not a service of the rig. Such beats are refused and
counted (metric ``heartbeats_refused``), and while they keep coming the rig is DEGRADED with the
first name refused.
"""

from dataclasses import dataclass

from ait import msgs
from ait.runtime import Input, Periodic, Service, param
from services import NAMES
from services.monitor.health import Beat, problems

UNREGISTERED = "unregistered names"  # the problem's key among the services' names


@dataclass(frozen=True)
class MonitorParams:
    silence_timeout_s: float = param(3.0, "a service not heard from for this long is reported silent")
    expected: tuple[str, ...] = param((), "services that must be present; missing ones are problems")


class Monitor(Service):
    """Watches the heartbeats of the rig's services and reports the rig's health."""

    name = "monitor"
    Params = MonitorParams
    inputs = (Input("HEARTBEAT", "on_heartbeat"),)
    periodic = (Periodic("check", hz=1.0),)

    def __init__(self, params: MonitorParams, ctx):
        super().__init__(params, ctx)
        self.beats: dict[str, Beat] = {}
        self.reported: dict[str, str] = {}
        self.accepted = frozenset(NAMES) | frozenset(params.expected)
        self.refused: tuple[int, str] | None = None  # when a beat was last refused, and the first name refused
        ctx.metrics["heartbeats_refused"] = 0

    def on_heartbeat(self, msg: msgs.heartbeat_t, now: int) -> None:
        if msg.name == self.name:
            return
        if msg.name not in self.accepted:
            self.ctx.metrics["heartbeats_refused"] += 1
            self.refused = (now, self.refused[1] if self.refused else msg.name)
            return
        if msg.name not in self.beats:
            self.ctx.log.info("monitor: %s is up (pid %d)", msg.name, msg.pid)
        metrics = dict(zip(msg.metric_names, msg.metric_values))
        self.beats[msg.name] = Beat(now, msg.state, msg.detail, metrics.get("cpu_share", 0.0))

    def check(self, now: int, dt: float) -> None:
        found = problems(self.beats, now, self.params.silence_timeout_s)
        found.update({name: "never heard from" for name in self.params.expected if name not in self.beats})
        if self.refused and now - self.refused[0] <= self.params.silence_timeout_s * 1e6:
            found[UNREGISTERED] = (f"{self.ctx.metrics['heartbeats_refused']} heartbeat(s) refused, the first "
                                   f"from {self.refused[1]!r}")
        for name in sorted(found.keys() | self.reported.keys()):
            if found.get(name) != self.reported.get(name):
                self.ctx.log.warning("monitor: %s %s", name, found.get(name, "is fine again"))
        self.reported = found
        self.ctx.metrics["services"] = len(self.beats)
        self.ctx.metrics["problems"] = len(found)
        self.ctx.metrics["rig_cpu_share"] = sum(beat.cpu_share for name, beat in self.beats.items()
                                                if "silent" not in found.get(name, ""))
        if found:
            detail = "; ".join(f"{name} {what}" for name, what in found.items())
            self.ctx.set_state(msgs.heartbeat_t.STATE_DEGRADED, detail)
        else:
            self.ctx.set_state(msgs.heartbeat_t.STATE_RUNNING)
