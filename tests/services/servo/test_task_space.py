"""Task-space algebra: least squares, nullspace, rotations, goals."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.robot.description import load_description
from ait.robot.kinematics import jacobian
from services.servo.goal import HOLD, POSE, ROTATION, TRANSLATION, VELOCITY, AxisCommand, Gains, follow, slowed
from services.servo.task_space import clip_norm, joint_velocities, rotated, rotation_error, rotation_vector, solve

DESCRIPTION = load_description()


def test_least_squares_of_a_two_link_arm_by_hand():
    jac = np.array([[-1.0, -1.0], [1.0, 0.0]])  # unit links at q = (0, pi/2)
    twist = np.array([0.0, 1.0])
    np.testing.assert_allclose(joint_velocities(jac, twist, np.ones(2), 0.0, np.zeros(2)), [1.0, -1.0])
    # (J^T J + I)^-1 J^T v = [[3, 1], [1, 2]]^-1 (1, 0) = (2, -1) / 5
    np.testing.assert_allclose(joint_velocities(jac, twist, np.ones(2), 1.0, np.zeros(2)), [0.4, -0.2])


def test_weighted_damped_least_squares_is_the_stacked_least_squares_problem():
    rng = np.random.default_rng(3)
    jac, twist, weights, damping = rng.normal(size=(6, 7)), rng.normal(size=6), rng.uniform(0.1, 2, 6), 0.01
    stacked = np.vstack([np.sqrt(weights)[:, None] * jac, np.sqrt(damping) * np.eye(7)])
    expected = np.linalg.lstsq(stacked, np.concatenate([np.sqrt(weights) * twist, np.zeros(7)]), rcond=None)[0]
    np.testing.assert_allclose(joint_velocities(jac, twist, weights, damping, np.zeros(7)), expected, atol=1e-12)


def test_the_nullspace_projection_leaves_the_task_velocity_unchanged():
    jac = jacobian(DESCRIPTION, DESCRIPTION.arm.neutral_rad)
    secondary = np.random.default_rng(4).normal(size=7)
    twist = np.array([0.1, 0.0, -0.05, 0.0, 0.2, 0.0])
    qd = joint_velocities(jac, twist, np.ones(6), 1e-3, np.zeros(7))
    projected = joint_velocities(jac, twist, np.ones(6), 1e-3, secondary) - qd
    np.testing.assert_allclose(jac @ (qd + projected), jac @ qd, atol=1e-10)
    np.testing.assert_allclose(joint_velocities(jac, np.zeros(6), np.ones(6), 1e-3, projected), projected, atol=1e-9)
    assert np.linalg.norm(projected) > 0.1  # one redundant degree of freedom is left


@pytest.mark.parametrize("rotvec", [(0.3, -0.2, 0.1), (0.0, 0.0, 1e-8), (np.pi, 0.0, 0.0), (0.0, 2.0, -2.2)])
def test_rotation_vectors_agree_with_scipy(rotvec):
    matrix = Rotation.from_rotvec(rotvec).as_matrix()
    np.testing.assert_allclose(Rotation.from_rotvec(rotation_vector(matrix)).as_matrix(), matrix, atol=1e-9)
    np.testing.assert_allclose(rotated(np.eye(3), np.array(rotvec)), matrix, atol=1e-12)


def test_rotation_error_turns_the_current_into_the_goal():
    current = Rotation.from_rotvec([0.1, 0.5, -0.3]).as_matrix()
    error = np.array([0.0, 0.2, 0.1])
    np.testing.assert_allclose(rotation_error(rotated(current, error), current), error, atol=1e-12)


def test_clip_norm_keeps_the_direction():
    np.testing.assert_allclose(clip_norm(np.array([3.0, 4.0]), 1.0), [0.6, 0.8])
    np.testing.assert_allclose(clip_norm(np.array([0.3, 0.4]), 1.0), [0.3, 0.4])


GAINS = Gains(pose_per_s=4.0, leash=0.01)
DT = 0.002


def command(mode, pose=np.zeros(3), velocity=(0.0, 0.0, 0.0), max_speed=0.1):
    return AxisCommand(mode, np.asarray(pose, dtype=float), np.array(velocity), max_speed)


def test_a_velocity_moves_the_goal_and_is_fed_forward():
    goal, twist = follow(TRANSLATION, command(VELOCITY, velocity=(0.1, 0, 0)), np.zeros(3), np.zeros(3), GAINS, DT)
    np.testing.assert_allclose(goal, [0.1 * DT, 0, 0])
    np.testing.assert_allclose(twist, [0.1 + 4.0 * 0.1 * DT, 0, 0])


def test_an_orientation_held_while_translating_does_not_drift():
    drifted = rotated(np.eye(3), np.array([0.0, 0.0, 0.005]))
    goal, twist = follow(ROTATION, command(VELOCITY), np.eye(3), drifted, Gains(4.0, 0.03), DT)
    np.testing.assert_allclose(goal, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(twist, [0.0, 0.0, -4.0 * 0.005], atol=1e-12)


def test_hold_is_a_velocity_of_zero():
    goal, twist = follow(TRANSLATION, command(HOLD, velocity=(1.0, 0, 0)), np.array([0, 0, 0.001]), np.zeros(3),
                         GAINS, DT)
    np.testing.assert_allclose(goal, [0, 0, 0.001])
    np.testing.assert_allclose(twist, [0, 0, 0.004])


def test_a_goal_held_back_by_a_limit_stays_on_the_leash():
    goal, twist = follow(TRANSLATION, command(VELOCITY, velocity=(0, 0, -0.1)), np.array([0, 0, -0.5]), np.zeros(3),
                         GAINS, DT)
    np.testing.assert_allclose(goal, [0, 0, -0.01])
    np.testing.assert_allclose(twist, [0, 0, -0.1 - 4.0 * 0.01])


def test_a_pose_is_approached_at_most_at_the_max_speed_plus_the_feed_forward():
    target = command(POSE, pose=(1.0, 0.0, 0.0), velocity=(0.0, 0.01, 0.0), max_speed=0.2)
    goal, twist = follow(TRANSLATION, target, np.zeros(3), np.zeros(3), GAINS, DT)
    np.testing.assert_allclose(goal, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(twist, [0.2, 0.01, 0.0])
    _, near = follow(TRANSLATION, command(POSE, pose=(0.01, 0, 0)), np.zeros(3), np.zeros(3), GAINS, DT)
    np.testing.assert_allclose(near, [0.04, 0, 0])


def test_a_slowed_command_goes_at_its_share_of_the_speed():
    _, twist = follow(TRANSLATION, slowed(command(VELOCITY, velocity=(0.1, 0, 0)), 0.25), np.zeros(3), np.zeros(3),
                      GAINS, DT)
    np.testing.assert_allclose(twist, [0.025 + 4.0 * 0.025 * DT, 0, 0])
    target = command(POSE, pose=(1.0, 0.0, 0.0), velocity=(0.0, 0.01, 0.0), max_speed=0.2)
    _, twist = follow(TRANSLATION, slowed(target, 0.5), np.zeros(3), np.zeros(3), GAINS, DT)
    np.testing.assert_allclose(twist, [0.1, 0.005, 0.0])


def test_a_target_that_is_no_pose_has_no_orientation_to_read():
    from services.servo.goal import axis_commands
    msg = msgs.servo_target_t()  # quaternion all zero: only a pose needs one
    translation, rotation = axis_commands(msg)
    assert translation.mode == rotation.mode == HOLD
    np.testing.assert_allclose(rotation.pose, np.eye(3))


def test_the_compiled_solve_pivots_and_refuses_a_singular_matrix():
    matrix = np.array([[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]])  # a zero first pivot
    vector = np.array([5.0, 3.0, 4.0])
    np.testing.assert_allclose(solve(matrix, vector), [1.0, 2.0, 1.0])
    with pytest.raises(np.linalg.LinAlgError):
        solve(np.array([[1.0, 2.0], [2.0, 4.0]]), np.array([1.0, 1.0]))
