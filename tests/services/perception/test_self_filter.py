"""The robot's points are found from its joint angles, at its true pose and with joint errors of a degree."""

import numpy as np
import pybullet
import pytest

from ait.robot.description import Box
from services.camera.mirror import HandAngles
from services.perception.cloud import points_from_depth
from services.perception.plane import find_table, standing_on
from services.perception.self_filter import RobotFilter
from tests.services.perception.conftest import DESCRIPTION, NEUTRAL_RAD, TABLE, joint_angles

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


def inside_one_by_one(robot_filter: RobotFilter, points_m: np.ndarray, joint_rad) -> np.ndarray:
    """The robot's points, shape by shape in each link's frame: what the filter computes at once."""
    inside = np.zeros(len(points_m), bool)
    poses = robot_filter.link2world(joint_rad)
    for link in robot_filter.links:
        in_link = (points_m - poses[link.name][:3, 3]) @ poses[link.name][:3, :3]
        for shape in link.shapes:
            q, m = in_link - shape.center_m, robot_filter.margin_m
            if isinstance(shape, Box):
                inside |= np.all(np.abs(q) <= np.multiply(shape.size_m, 0.5) + m, axis=1)
            else:
                axial = q[:, "xyz".index(shape.axis)]
                inside |= ((np.abs(axial) <= shape.length_m / 2 + m)
                           & (np.sum(q ** 2, axis=1) - axial ** 2 <= (shape.radius_m + m) ** 2))
    return inside


@pytest.mark.parametrize("margin_m", [0.0, 0.025, 0.1])
def test_the_shapes_tested_at_once_find_the_points_each_shape_finds(margin_m):
    robot_filter, rng = RobotFilter(DESCRIPTION, margin_m), np.random.default_rng(5)
    for _ in range(5):
        angles = joint_angles(NEUTRAL_RAD + rng.normal(0.0, 0.4, 7), PRESHAPED)
        links = np.array([pose[:3, 3] for pose in robot_filter.link2world(angles).values()])
        points = links[rng.integers(len(links), size=20000)] + rng.normal(0.0, 0.08, (20000, 3))
        expected = inside_one_by_one(robot_filter, points, angles)
        assert 0.05 < expected.mean() < 0.95
        assert (robot_filter.robot_points(points, angles) == expected).all()


def test_the_link_poses_are_kept_for_the_same_angles_and_worked_out_for_new_ones(robot_filter):
    angles = joint_angles(NEUTRAL_RAD, PRESHAPED)
    poses = robot_filter.link2world(angles)
    assert robot_filter.link2world(dict(angles)) is poses
    assert not any(pose.flags.writeable for pose in poses.values())
    turned = robot_filter.link2world(angles | {"wam_j1": angles["wam_j1"] + 0.1})
    assert turned is not poses and not np.allclose(turned["wam_link7"], poses["wam_link7"])
    assert robot_filter.link2world(angles)["wam_link7"] == pytest.approx(poses["wam_link7"])
