"""Nullspace objectives, joint PI and stall detection, compliance, hand commands."""

import numpy as np
import pytest

from ait import msgs
from ait.robot.description import load_description
from ait.robot.kinematics import elbow_position, link_frames
from ait.runtime import ParamError
from services.servo.compliance import UnknownProfile, find_profile, unwanted_force, world_force, yield_velocity
from services.servo.hand import IDLE, POSITION, VELOCITY, hand_motors
from services.servo.joint_control import JointLoop, StallDetector
from services.servo.nullspace import away_from_table, toward_pose
from services.servo.params import ServoParams

DESCRIPTION = load_description()


def hinge_penalty(q, margin):
    return 0.5 * max(0.0, margin - elbow_position(DESCRIPTION, q)[2]) ** 2


def test_the_elbow_push_is_down_the_gradient_of_the_hinge_penalty():
    q, margin, gain = DESCRIPTION.arm.neutral_rad + 0.1, 1.0, 20.0  # the elbow (~0.8 m) below a 1 m margin
    step = 1e-6
    gradient = np.array([(hinge_penalty(q + step * e, margin) - hinge_penalty(q - step * e, margin)) / (2 * step)
                         for e in np.eye(7)])
    pushed = away_from_table(link_frames(DESCRIPTION, q), 0.0, margin, gain)
    np.testing.assert_allclose(pushed, -gain * gradient, atol=1e-6)
    assert np.all(pushed[3:] == 0.0), "only the joints above the elbow move it"


def test_an_elbow_above_the_margin_is_left_alone_and_the_neutral_pull_is_proportional():
    q = DESCRIPTION.arm.neutral_rad
    assert np.all(away_from_table(link_frames(DESCRIPTION, q), 0.0, 0.15, 20.0) == 0.0)
    np.testing.assert_allclose(toward_pose(np.zeros(2), np.array([1.0, -2.0]), 0.5), [0.5, -1.0])


LOOP = JointLoop(velocity_gains=np.array([2.0]), integral_gains=np.array([10.0]), pid_limits=np.array([1.5]),
                 motor_limits=np.array([4.0]))


def test_pi_torques_within_the_pid_then_the_motor_limits():
    def torque(qd_command, qd, lead, gravity, feedforward=0.0, scale=1.0):
        return LOOP.torques(np.array([qd_command]), np.array([qd]), np.array([lead]), np.array([gravity]),
                            np.array([feedforward]), np.array([scale]))[0]
    assert torque(0.3, 0.2, 0.01, 0.0) == pytest.approx(2 * 0.1 + 10 * 0.01)
    assert torque(1.0, 0.5, 0.1, 2.0) == pytest.approx(2.0 + 1.5)  # PI 2 N m clipped to 1.5
    assert torque(1.0, 0.5, 0.1, 3.0) == pytest.approx(4.0)  # 4.5 clipped to the motor's 4
    assert torque(0.3, 0.2, 0.01, 1.0, scale=0.5) == pytest.approx(1.0 + 0.5 * 0.3)
    assert torque(0.3, 0.2, 0.01, 1.0, feedforward=0.4) == pytest.approx(1.0 + 0.3 + 0.4)
    assert torque(0.3, 0.2, 0.01, 1.0, feedforward=-0.4, scale=0.5) == pytest.approx(1.0 + 0.5 * (0.3 - 0.4))
    assert torque(0.3, 0.2, 0.01, 1.0, feedforward=1.5) == pytest.approx(1.0 + 1.5)  # the controller's share clipped


def test_a_stall_ramps_the_joint_down_and_recovers_when_commanded_away():
    detector = StallDetector(np.array([5.0, 5.0]), ramp_s=0.5, release_rad_s=0.02)
    pushed = np.array([6.0, 1.0])
    assert not detector.update(pushed, np.array([0.1, 0.1]), 0.1).any()
    np.testing.assert_array_equal(detector.stalled, [True, False])
    np.testing.assert_allclose(detector.scale, [0.8, 1.0])
    for _ in range(10):
        detector.update(pushed, np.array([0.1, 0.1]), 0.1)
    np.testing.assert_allclose(detector.scale, [0.0, 1.0])
    recovered = detector.update(np.array([0.0, 0.0]), np.array([-0.05, 0.1]), 0.1)
    np.testing.assert_array_equal(recovered, [True, False])
    np.testing.assert_allclose(detector.scale, [0.2, 1.0])


def test_a_copy_of_the_stall_detector_stays_as_it_was_when_the_detector_goes_on():
    """The servo keeps one to do a step again with a newer target."""
    detector = StallDetector(np.array([5.0, 5.0]), ramp_s=0.5, release_rad_s=0.02)
    detector.update(np.array([6.0, 1.0]), np.array([0.1, 0.1]), 0.1)
    saved = detector.copy()
    detector.update(np.array([0.0, 6.0]), np.array([-0.05, 0.1]), 0.1)  # J1 recovers, J2 stalls
    np.testing.assert_array_equal(detector.stalled, [False, True])
    np.testing.assert_array_equal(saved.stalled, [True, False])
    np.testing.assert_allclose(saved.scale, [0.8, 1.0])
    assert saved.engaged


def test_the_compliance_offset_for_a_known_jacobian_and_force():
    flange = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # flange x along world y
    force = world_force(np.array([10.0, 0.0, 0.0]), flange)
    np.testing.assert_allclose(force, [0.0, 10.0, 0.0])
    profile = find_profile("table/free")  # deadband 5 N, no reference force
    beyond = unwanted_force(force, profile)
    np.testing.assert_allclose(beyond, [0.0, 5.0, 0.0])
    np.testing.assert_allclose(unwanted_force(np.array([0.0, 0.0, 4.0]), profile), 0.0)
    jac_linear = np.array([[1.0, 0.0], [0.5, 2.0], [0.0, 1.0]])
    np.testing.assert_allclose(yield_velocity(jac_linear, beyond, 0.01), [0.01 * 2.5, 0.01 * 10.0])


def test_a_reference_force_is_what_the_hand_is_meant_to_push_with():
    lever = find_profile("door/door_lever")  # (0, 0, -10) N, deadband 6 N
    np.testing.assert_allclose(unwanted_force(np.array([0.0, 0.0, -10.0]), lever), 0.0)
    np.testing.assert_allclose(unwanted_force(np.array([0.0, 0.0, 0.0]), lever), [0.0, 0.0, 4.0])


def test_profiles_by_name():
    assert find_profile("free").deadband_n == 5.0
    assert find_profile("grasp").deadband_n == 3.0, "a bare task name: the most cautious of the library"
    assert find_profile("cube_50mm/grasp").deadband_n == 4.0
    with pytest.raises(UnknownProfile, match="no compliance profile 'nope'"):
        find_profile("nope")


def hand_target(mode, **fields):
    msg = msgs.servo_target_t()
    msg.hand_mode = mode
    for name, value in fields.items():
        setattr(msg, name, value)
    return msg


def test_hand_commands_for_each_mode():
    Target = msgs.servo_target_t
    assert hand_motors(None, 2.4).modes == (IDLE,) * 4
    assert hand_motors(hand_target(Target.HAND_KEEP), 2.4).modes == (IDLE,) * 4
    velocity = hand_motors(hand_target(Target.HAND_VELOCITY, hand_velocity=-0.5), 2.4)
    assert velocity.modes == (VELOCITY, VELOCITY, VELOCITY, IDLE) and velocity.values[:3] == (-1.2,) * 3
    preset = hand_motors(hand_target(Target.HAND_PRESET, hand_preset=[1.0, 1.1, 1.2, 0.5]), 2.4)
    assert preset.modes == (POSITION,) * 4 and preset.values == (1.0, 1.1, 1.2, 0.5)
    squeeze = hand_motors(hand_target(Target.HAND_SQUEEZE, squeeze=0.3), 2.4)
    assert squeeze.values[:3] == (2.4,) * 3 and squeeze.efforts == (0.3, 0.3, 0.3, 1.0)


def test_a_pinch_closes_f1_and_f2_and_leaves_the_thumb_where_it_is():
    Target = msgs.servo_target_t
    still = [False, False, True]
    close = hand_motors(hand_target(Target.HAND_VELOCITY, hand_velocity=0.5, hand_finger_still=still), 2.4)
    assert close.modes == (VELOCITY, VELOCITY, IDLE, IDLE) and close.values == (1.2, 1.2, 0.0, 0.0)
    squeeze = hand_motors(hand_target(Target.HAND_SQUEEZE, squeeze=0.3, hand_finger_still=still), 2.4)
    assert squeeze.modes == (VELOCITY, VELOCITY, IDLE, IDLE) and squeeze.efforts == (0.3, 0.3, 1.0, 1.0)


@pytest.mark.parametrize("slowdown_s", [0.0, 0.101])
def test_the_deadman_slowdown_lies_within_its_timeout(slowdown_s):
    with pytest.raises(ParamError, match=r"must be within \(0, deadman_timeout_s = 0.1\] s") as raised:
        ServoParams(deadman_timeout_s=0.1, deadman_slowdown_s=slowdown_s)
    assert raised.value.args[1] == "deadman_slowdown_s"
