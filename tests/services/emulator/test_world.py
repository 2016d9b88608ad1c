"""The emulator's physics model against the robot description (real PyBullet, no bus)."""

import numpy as np
import pybullet
import pytest

from ait.robot.description import load_description
from ait.robot.pybullet_robot import load_robot
from services.emulator.world import World

DESCRIPTION = load_description()


def joint_inertia(client: int, robot, q) -> np.ndarray:
    """The arm's joint-space mass matrix at q (fingers open)."""
    movable = [j for j in range(pybullet.getNumJoints(robot.body, physicsClientId=client))
               if pybullet.getJointInfo(robot.body, j, physicsClientId=client)[2] != pybullet.JOINT_FIXED]
    positions = dict(zip(robot.arm_joints, q))
    matrix = np.array(pybullet.calculateMassMatrix(robot.body, [float(positions.get(j, 0.0)) for j in movable],
                                                   physicsClientId=client))
    arm = [movable.index(j) for j in robot.arm_joints]
    return matrix[np.ix_(arm, arm)]


def test_each_drive_s_reflected_inertia_is_on_its_joint():
    """PyBullet has no armature; put on each link as a disk on its joint axis, a drive's inertia is
    felt in full by its own joint and, less, by the joints before it that turn the link."""
    world = World(control_hz=500.0, substeps=1)
    bare = pybullet.connect(pybullet.DIRECT)
    try:
        q = DESCRIPTION.arm.neutral_rad
        added = np.diag(joint_inertia(world.client, world.robot, q) - joint_inertia(bare, load_robot(bare), q))
    finally:
        world.close()
        pybullet.disconnect(bare)
    rotor = DESCRIPTION.arm.rotor_inertia_kg_m2
    assert added[-1] == pytest.approx(rotor[-1], rel=1e-6), "J7: nothing after it"
    assert np.all(added >= rotor * (1 - 1e-6))
    assert np.all(added <= np.cumsum(rotor[::-1])[::-1] + 1e-9), "at most all the drives after it"
