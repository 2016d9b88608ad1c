"""Scripted teleop: USER_COMMAND from a file of timed segments instead of a BCI, to drive the rig
reproducibly (bench runs, demos, tests of everything downstream of the decoder).

The script starts when the service does; each tick sends the segment in force, stamped with the
tick's time as the input's. At the end the script starts over, or the service falls silent and
the servo's deadman stops the arm.
"""

from dataclasses import dataclass

from ait import msgs
from ait.runtime import ParamError, Periodic, Service, param
from ait.services.teleop.script import Segment, load_script


@dataclass(frozen=True)
class TeleopParams:
    script_path: str = param("", "YAML list of segments {duration_s, velocity_m_s: [x, y, z], grasp}; required")
    rate_hz: float = param(50.0, "commands per second (a whole number of us per command)")
    loop: bool = param(True, "start the script over at its end; false: stop sending")


class Teleop(Service):
    """Sends USER_COMMAND from a script of timed velocity and grasp segments."""

    name = "teleop"
    Params = TeleopParams
    outputs = ("USER_COMMAND",)
    periodic = (Periodic("tick", hz="rate_hz"),)

    def start(self, now: int) -> None:
        if not self.params.script_path:
            raise ParamError("teleop: script_path is empty; give a YAML script (--set script_path=PATH)")
        self.script = load_script(self.params.script_path)
        self.started_us = now
        self.ctx.metrics.update(commands=0, loops=0)

    def tick(self, now: int, dt: float) -> None:
        loops, elapsed_us = divmod(now - self.started_us, self.script.duration_us)
        if loops and not self.params.loop:
            return
        self.ctx.metrics["loops"] = loops
        self.ctx.metrics["commands"] += 1
        self.ctx.publish("USER_COMMAND", command(now, self.script.segment_at(elapsed_us)))


def command(now: int, segment: Segment) -> msgs.user_command_t:
    msg = msgs.user_command_t()
    msg.utime = now
    msg.velocity = segment.velocity_m_s
    msg.grasp_velocity = segment.grasp
    msg.source = "script"
    return msg
