"""The emulator's physics model against the robot description (real PyBullet, no bus)."""

import numpy as np
import pybullet
import pytest

from ait.robot.description import load_description
from ait.robot.pybullet_robot import load_robot
from services.emulator.hand import MODE_VELOCITY, BarrettHand
from services.emulator.safety import MotorOutput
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


def test_the_joint_reading_is_the_physics_as_it_is_after_a_step_or_a_reset():
    """A step reads the joints once and keeps the reading: a step or a reset that moves them reads
    them again, and what the arm and hand report is PyBullet's own state."""
    world = World(control_hz=500.0, substeps=1)
    try:
        world.reset("empty", "home")
        home = world.arm_state()[0]
        world.reset("empty", "neutral")
        q, qd = world.arm_state()
        np.testing.assert_array_equal(q, DESCRIPTION.arm.poses_rad["neutral"])
        assert not np.array_equal(q, home)
        assert isinstance(q, tuple), "shared until the physics changes: immutable"
        hand = BarrettHand()
        hand.command([MODE_VELOCITY] * 4, [1.0, 1.0, 1.0, 0.5], [1.0] * 4)  # close the fingers, spread
        for _ in range(50):
            world.step(MotorOutput(np.zeros(7), shorted=True), hand)
        states = pybullet.getJointStates(world.robot.body, world._read_joints, physicsClientId=world.client)
        q, qd = world.arm_state()
        np.testing.assert_array_equal(q, [s[0] for s in states[:7]])
        np.testing.assert_array_equal(qd, [s[1] for s in states[:7]])
        reading = world.hand_state()
        assert reading.inner_rad == tuple(s[0] for s in states[8:11])
        assert reading.inner_rad[0] > 0.05, "the fingers closed"
        world.reset("empty", "neutral")
        assert world.hand_state().inner_rad == (0.0, 0.0, 0.0), "a reset opens the hand, read anew"
    finally:
        world.close()


def test_hand_drives_are_set_again_after_a_reset():
    """Drives equal to those already set are not sent again; a reset sends them all, so a hand held
    still before the reset is held still after it."""
    world = World(control_hz=500.0, substeps=1)
    try:
        world.reset("empty", "neutral")
        hand = BarrettHand()
        brake = MotorOutput(np.zeros(7), shorted=True)
        world.step(brake, hand)
        assert world._hand_drives_set, "the first step sets the drives"
        world.reset("empty", "neutral")
        assert not world._hand_drives_set
        for _ in range(100):
            world.step(brake, hand)
        assert max(abs(a) for a in world.hand_state().inner_rad) < 1e-3, "the idle hand holds"
    finally:
        world.close()
