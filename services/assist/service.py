"""The assist service: one SERVO_TARGET and one ASSIST_STATUS per USER_COMMAND.

It answers each command as it arrives, so the chain's latency is the decoder's bins and the
servo's tick, never a timer of its own; a silent user means silent targets, and the servo's
deadman stops the arm.
"""

from dataclasses import dataclass

from scipy.spatial.transform import Rotation

from ait import msgs
from ait.robot import grasp_pose, load_description
from ait.runtime import Input, ParamError, Service, param
from ait.services.assist.direct import Wrist, direct_status, direct_target

MODES = ("dc",)


@dataclass(frozen=True)
class AssistParams:
    mode: str = param("dc", f"assistance: {', '.join(MODES)} (direct control: the user's velocities as they are)")
    wrist_pose: str = param("neutral", "named arm pose of the robot description whose wrist orientation is held")
    max_angular_speed: float = param(0.5, "rad/s, speed cap of the wrist's return to its held orientation")
    compliance_profile: str = param("free", "model-library compliance profile sent to the servo")


class Assist(Service):
    """Turns USER_COMMAND into SERVO_TARGET and reports what it does in ASSIST_STATUS."""

    name = "assist"
    Params = AssistParams
    inputs = (Input("USER_COMMAND", "on_command"),)
    outputs = ("SERVO_TARGET", "ASSIST_STATUS")

    def start(self, now: int) -> None:
        p = self.params
        if p.mode not in MODES:
            raise ParamError(f"assist: mode {p.mode!r} is not one of {', '.join(MODES)}")
        if p.max_angular_speed <= 0:
            raise ParamError(f"assist: max_angular_speed must be positive, not {p.max_angular_speed}")
        description = load_description()
        poses = description.arm.poses_rad
        if p.wrist_pose not in poses:
            raise ParamError(f"assist: wrist_pose {p.wrist_pose!r} is not one of {', '.join(poses)}")
        orientation = Rotation.from_matrix(grasp_pose(description, poses[p.wrist_pose])[:3, :3]).as_quat()
        self.wrist = Wrist(tuple(float(v) for v in orientation), p.max_angular_speed)
        self.ctx.metrics.update(commands=0)

    def on_command(self, msg: msgs.user_command_t, now: int) -> None:
        self.ctx.metrics["commands"] += 1
        self.ctx.publish("SERVO_TARGET", direct_target(msg, self.wrist, self.params.compliance_profile, now))
        self.ctx.publish("ASSIST_STATUS", direct_status(msg, now))
