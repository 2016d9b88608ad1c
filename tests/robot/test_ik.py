"""Batched inverse kinematics against the forward kinematics it inverts."""

import numpy as np

from ait.robot.description import load_description
from ait.robot.ik import solve_grasp_poses
from ait.robot.kinematics import grasp_pose

DESCRIPTION = load_description()
LIMITS = DESCRIPTION.arm.position_limits_rad
NEUTRAL = DESCRIPTION.arm.neutral_rad


def test_poses_of_known_joint_angles_are_reached_and_far_ones_are_not():
    rng = np.random.default_rng(3)
    known = [NEUTRAL + rng.uniform(-0.3, 0.3, 7) for _ in range(5)]
    goals = [grasp_pose(DESCRIPTION, q) for q in known]
    too_far = grasp_pose(DESCRIPTION, NEUTRAL)
    too_far[:3, 3] = [2.0, 0.0, 0.3]  # the WAM reaches about 1 m
    reached, q = solve_grasp_poses(DESCRIPTION, np.array(goals + [too_far]), NEUTRAL, LIMITS[:, 0], LIMITS[:, 1])
    assert reached.tolist() == [True] * 5 + [False]
    for goal, angles in zip(goals, q[:5]):
        np.testing.assert_allclose(grasp_pose(DESCRIPTION, angles)[:3, 3], goal[:3, 3], atol=2e-3)
    assert np.all((q >= LIMITS[:, 0]) & (q <= LIMITS[:, 1]))


def test_a_pose_reached_only_past_a_joint_limit_is_not_reached():
    lower, upper = LIMITS[:, 0].copy(), LIMITS[:, 1].copy()
    beyond = NEUTRAL.copy()
    beyond[0] += 1.2  # the hand far round to the side: J3 alone cannot swing it there
    upper[0] = NEUTRAL[0] + 0.1  # J1 may not turn that far
    reached, q = solve_grasp_poses(DESCRIPTION, grasp_pose(DESCRIPTION, beyond)[None], NEUTRAL, lower, upper)
    assert not reached[0] and q[0, 0] <= upper[0]
