"""Direct control: the user's velocities as they are, the wrist held at a fixed orientation.

In the paper's experiments the user commands 4 DoF in both modes; the computer holds the rest. The
translation is a velocity target, so the servo's workspace limits, elbow avoidance and compliance
still apply; the orientation is a pose target, so it comes back after a contact turned the hand.
The assist service (mode dc, and AIT without assistance) and the calibration experimenter (step 2's
attenuated command) both send it.
"""

from dataclasses import dataclass

from ait import msgs

Target = msgs.servo_target_t


@dataclass(frozen=True)
class Wrist:
    orientation_xyzw: tuple[float, float, float, float]  # grasp frame to world
    max_angular_speed_rad_s: float


def direct_target(command: msgs.user_command_t, wrist: Wrist, compliance_profile: str, now: int) -> Target:
    """The SERVO_TARGET that passes ``command`` to the servo."""
    target = Target()
    target.utime, target.cause_utime = now, command.utime
    target.translation_mode, target.rotation_mode = Target.TARGET_VELOCITY, Target.TARGET_POSE
    target.linear_velocity = list(command.velocity)
    target.orientation = list(wrist.orientation_xyzw)
    target.max_angular_speed = wrist.max_angular_speed_rad_s
    target.hand_mode, target.hand_velocity = Target.HAND_VELOCITY, command.grasp_velocity
    target.compliance_profile = compliance_profile
    return target


def direct_status(command: msgs.user_command_t, now: int) -> msgs.assist_status_t:
    """ASSIST_STATUS of direct control: no goals, the user in full control of arm and hand."""
    status = msgs.assist_status_t()
    status.utime, status.cause_utime = now, command.utime
    status.mode = msgs.assist_status_t.MODE_DC
    status.chosen_track_id = -1
    status.progress, status.confidence, status.alpha = 1.0, 0.0, 1.0
    status.hand_assist = msgs.assist_status_t.HAND_USER
    return status
