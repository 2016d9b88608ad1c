"""A stand-in experimenter for the study's tests: replays a hand-made TRIAL_EVENT sequence, and
instructs the subject to carry the object to a destination at each START so the arm moves.

Not a trials service: it judges nothing, it says what the script says when the script says it.
"""

from dataclasses import dataclass

from ait import msgs
from ait.runtime import Periodic, Service, param

E = msgs.trial_event_t
# (s since the block's start, event, s since START): two trials of 4 s each, 1 s apart
SCRIPT = ((0.5, E.EVENT_START, 0.0), (2.0, E.EVENT_GRASP, 1.5), (2.5, E.EVENT_DROP, 2.0),
          (3.0, E.EVENT_GRASP, 2.5), (4.5, E.EVENT_SUCCESS, 4.0),
          (5.5, E.EVENT_START, 0.0), (9.5, E.EVENT_TIMEOUT, 4.0))
DESTINATION_M = (0.5, -0.5, 0.25)


@dataclass(frozen=True)
class ScriptedParams:
    protocol: str = param("arat", "protocol named in the events")
    object: str = param("cube_50mm", "object named in the events and the instruction")
    mode: str = param("dc", "mode named in the events")
    trials: int = param(2, "unused: the script has its own")


class ScriptedExperimenter(Service):
    name = "scripted_experimenter"
    Params = ScriptedParams
    outputs = ("TRIAL_EVENT", "TASK")
    periodic = (Periodic("tick", hz=100.0),)

    def start(self, now: int) -> None:
        self.begin, self.next = now, 0

    def tick(self, now: int, dt: float) -> None:
        while self.next < len(SCRIPT) and now - self.begin >= round(SCRIPT[self.next][0] * 1e6):
            _, kind, elapsed_s = SCRIPT[self.next]
            self.next += 1
            if kind == E.EVENT_START:
                task = msgs.task_t()
                task.utime, task.action, task.object = now, msgs.task_t.ACTION_TRANSPORT, self.params.object
                task.destination = list(DESTINATION_M)
                self.ctx.publish("TASK", task)
            event = E()
            event.utime, event.protocol, event.mode, event.event = now, self.params.protocol, self.params.mode, kind
            event.object, event.elapsed_s = self.params.object, elapsed_s
            self.ctx.publish("TRIAL_EVENT", event)


SCRIPTED = f"{__name__}:ScriptedExperimenter"  # for a study's rig config: a service by module:Class
