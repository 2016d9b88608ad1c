"""The committed URDF is what the description generates, and its limits are the description's."""

import numpy as np
import pybullet
import pytest

from ait.robot.links import ARM_JOINTS, HAND_JOINTS, INNER_JOINTS, OUTER_JOINTS, SPREAD_JOINTS
from ait.robot.urdf import DEFAULT_URDF_PATH, urdf_text


def test_committed_urdf_matches_a_fresh_generation(desc):
    assert DEFAULT_URDF_PATH.read_text() == urdf_text(desc), (
        f"{DEFAULT_URDF_PATH} is stale: run `python -m ait.robot.urdf` and commit the result")


def _loaded_limits(robot, name: str) -> tuple[float, float, float, float]:
    """(lower, upper, effort, velocity) as PyBullet read them from the URDF."""
    info = pybullet.getJointInfo(robot.body, robot.joints[name], physicsClientId=robot.client)
    return info[8], info[9], info[10], info[11]


def test_arm_joint_limits_are_the_description_s(desc, robot):
    arm = desc.arm
    for i, name in enumerate(ARM_JOINTS):
        expected = (*arm.position_limits_rad[i], arm.motor_torque_limits_n_m[i], arm.velocity_limits_rad_s[i])
        np.testing.assert_allclose(_loaded_limits(robot, name), expected, atol=1e-9, err_msg=name)


@pytest.mark.parametrize("names, kind", [(SPREAD_JOINTS, "spread"), (INNER_JOINTS, "inner"),
                                         (OUTER_JOINTS, "outer")])
def test_hand_joint_limits_are_the_description_s(desc, robot, names, kind):
    limits = getattr(desc.hand, kind)
    for name in names:
        expected = (limits.lower_rad, limits.upper_rad, limits.effort_n_m, limits.velocity_rad_s)
        np.testing.assert_allclose(_loaded_limits(robot, name), expected, atol=1e-9, err_msg=name)
    assert set(names) <= set(HAND_JOINTS)
