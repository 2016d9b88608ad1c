"""The robot's points are found from its joint angles, at its true pose and with joint errors of a degree."""

import numpy as np
import pybullet
import pytest

from services.camera.mirror import HandAngles
from services.perception.cloud import points_from_depth
from services.perception.plane import find_table, standing_on
from tests.services.perception.conftest import NEUTRAL_RAD, TABLE, joint_angles

PRESHAPED = HandAngles(0.4, (0.9, 1.0, 1.1), (0.3, 0.35, 0.4))


def test_link_poses_are_those_of_the_urdf_in_pybullet(camera, robot_filter):
    arm_rad = NEUTRAL_RAD + np.linspace(-0.3, 0.3, 7)
    camera.mirror.pose_robot(arm_rad, PRESHAPED)
    poses = robot_filter.link2world(joint_angles(arm_rad, PRESHAPED))
    robot = camera.mirror.robot
    for name, index in robot.links.items():
        state = pybullet.getLinkState(robot.body, index, computeForwardKinematics=True, physicsClientId=robot.client)
        rotation = np.reshape(pybullet.getMatrixFromQuaternion(state[5]), (3, 3))
        assert poses[name][:3, 3] == pytest.approx(state[4], abs=1e-6), name
        assert poses[name][:3, :3] == pytest.approx(rotation, abs=1e-6), name


@pytest.mark.parametrize("error_deg", [0.0, 1.0, -1.0])
def test_every_robot_point_over_the_table_is_found_with_joint_errors(camera, robot_filter, error_deg):
    signs = np.random.default_rng(3).choice([-1.0, 1.0], 7)
    frame = camera.frame([TABLE], NEUTRAL_RAD + np.radians(error_deg) * signs, PRESHAPED)
    points, _ = points_from_depth(frame.depth_m, frame.intrinsics, frame.camera2world)
    above = points[standing_on(find_table(points), points)]
    assert len(above) > 1000, "the arm and the hand stand over the table"
    assert robot_filter.robot_points(above, joint_angles(NEUTRAL_RAD, PRESHAPED)).mean() > 0.995


def test_a_joint_without_an_angle_is_named(robot_filter):
    angles = joint_angles()
    del angles["bh_f2_outer"]
    with pytest.raises(KeyError, match="bh_f2_outer"):
        robot_filter.robot_points(np.zeros((1, 3)), angles)
