"""Direct control's target and status, field by field."""

from ait import msgs
from ait.direct_control import Wrist, direct_status, direct_target

Target = msgs.servo_target_t
WRIST = Wrist((0.7071068, 0.7071068, 0.0, 0.0), 0.5)


def command(velocity=(0.05, -0.1, 0.02), grasp=0.4) -> msgs.user_command_t:
    msg = msgs.user_command_t()
    msg.utime, msg.velocity, msg.grasp_velocity, msg.source = 1_000, velocity, grasp, "test"
    return msg


def test_the_users_velocity_and_grasp_pass_through_with_the_wrist_held():
    target = direct_target(command(), WRIST, "free", now=1_500)
    assert (target.utime, target.cause_utime) == (1_500, 1_000)
    assert (target.translation_mode, target.rotation_mode) == (Target.TARGET_VELOCITY, Target.TARGET_POSE)
    assert list(target.linear_velocity) == [0.05, -0.1, 0.02]
    assert list(target.angular_velocity) == [0.0, 0.0, 0.0]
    assert list(target.orientation) == list(WRIST.orientation_xyzw) and target.max_angular_speed == 0.5
    assert (target.hand_mode, target.hand_velocity) == (Target.HAND_VELOCITY, 0.4)
    assert target.compliance_profile == "free"


def test_the_status_of_direct_control_gives_the_user_everything():
    status = direct_status(command(), now=1_500)
    assert (status.mode, status.cause_utime, status.num_goals, status.chosen_track_id) == (
        msgs.assist_status_t.MODE_DC, 1_000, 0, -1)
    assert (status.alpha, status.confidence, status.progress) == (1.0, 0.0, 1.0)
    assert status.hand_assist == msgs.assist_status_t.HAND_USER and not status.breakaway
