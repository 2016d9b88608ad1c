"""The URDF in PyBullet: its frames are the DH model's, and the model's gravity torques hold it."""

import numpy as np
import pybullet
from scipy.spatial.transform import Rotation

from ait.robot.kinematics import flange_pose, grasp_pose, gravity_torques
from ait.robot.links import FLANGE_LINK, INNER_JOINTS

POSE = np.array([0.3, 0.6, 0.2, 1.2, 0.3, 0.5, 0.2])  # reaching forward, far from singularities


def _link_pose(robot, link: int) -> np.ndarray:
    """``link2world`` (4, 4) of a link's URDF frame (not its centre of mass)."""
    state = pybullet.getLinkState(robot.body, link, computeForwardKinematics=True, physicsClientId=robot.client)
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_quat(state[5]).as_matrix()
    pose[:3, 3] = state[4]
    return pose


def _hold_hand_open(robot) -> None:
    pybullet.setJointMotorControlArray(robot.body, robot.hand_joints, pybullet.POSITION_CONTROL,
                                       targetPositions=[0.0] * 8, forces=[10.0] * 8, physicsClientId=robot.client)


def _grasp_travel_m(robot, seconds: float, torques) -> float:
    """How far the grasp frame moves from POSE in ``seconds`` under ``torques(q)``, motors off."""
    robot.set_arm_positions(POSE)
    robot.disable_default_motors()
    _hold_hand_open(robot)
    start = _link_pose(robot, robot.grasp_link)[:3, 3]
    time_step_s = pybullet.getPhysicsEngineParameters(physicsClientId=robot.client)["fixedTimeStep"]
    for _ in range(round(seconds / time_step_s)):
        q, _ = robot.read_arm()
        pybullet.setJointMotorControlArray(robot.body, robot.arm_joints, pybullet.TORQUE_CONTROL,
                                           forces=torques(q), physicsClientId=robot.client)
        pybullet.stepSimulation(physicsClientId=robot.client)
    return float(np.linalg.norm(_link_pose(robot, robot.grasp_link)[:3, 3] - start))


def test_indices_by_name(robot):
    def joint_type(index):
        return pybullet.getJointInfo(robot.body, index, physicsClientId=robot.client)[2]

    assert robot.arm_joints == tuple(range(7))
    assert joint_type(robot.ft_joint) == pybullet.JOINT_FIXED
    assert robot.links["ft_sensor"] == robot.ft_joint  # the sensor is the F/T joint's child
    assert [joint_type(j) for j in robot.hand_joints] == [pybullet.JOINT_REVOLUTE] * 8
    assert len({robot.palm_link, robot.grasp_link, *np.ravel(robot.finger_links)}) == 8


def test_pybullet_frames_equal_the_dh_model(desc, robot):
    limits = desc.arm.position_limits_rad
    configurations = [np.zeros(7), *np.random.default_rng(3).uniform(limits[:, 0], limits[:, 1], size=(20, 7))]
    for q in configurations:
        robot.set_arm_positions(q)
        np.testing.assert_allclose(robot.read_arm()[0], q, atol=1e-12)
        for link, model in ((robot.links[FLANGE_LINK], flange_pose(desc, q)), (robot.grasp_link, grasp_pose(desc, q))):
            simulated = _link_pose(robot, link)
            assert np.linalg.norm(simulated[:3, 3] - model[:3, 3]) < 1e-3
            angle = Rotation.from_matrix(simulated[:3, :3].T @ model[:3, :3]).magnitude()
            assert np.degrees(angle) < 0.5


def test_without_torques_the_arm_falls(robot):
    assert _grasp_travel_m(robot, 1.0, lambda q: np.zeros(7)) > 0.05


def test_the_model_s_gravity_torques_hold_the_arm_still(desc, robot):
    assert _grasp_travel_m(robot, 2.0, lambda q: gravity_torques(desc, q)) < 0.002


def test_the_model_s_gravity_torques_equal_pybullet_inverse_dynamics(desc, robot):
    for q in np.random.default_rng(4).uniform(-1.0, 1.0, size=(5, 7)):
        joints = np.concatenate([q, np.zeros(8)])  # hand open
        simulated = pybullet.calculateInverseDynamics(robot.body, list(joints), [0.0] * 15, [0.0] * 15,
                                                      physicsClientId=robot.client)
        np.testing.assert_allclose(simulated[:7], gravity_torques(desc, q), atol=1e-6)


def test_closed_fingers_stay_clear_of_the_palm(desc, robot):
    """Fully closed, the fingers curl over the palm without reaching into it, and nothing of the
    hand touches the arm."""
    for name in INNER_JOINTS:
        pybullet.resetJointState(robot.body, robot.joints[name], desc.hand.inner.upper_rad,
                                 physicsClientId=robot.client)
    pybullet.performCollisionDetection(physicsClientId=robot.client)
    inner_links = [inner for inner, _ in robot.finger_links]
    overlap = [pybullet.getClosestPoints(robot.body, robot.body, 0.0, linkIndexA=link, linkIndexB=robot.palm_link,
                                         physicsClientId=robot.client) for link in inner_links]
    assert not any(point[8] < 0 for points in overlap for point in points)
    contacts = pybullet.getContactPoints(robot.body, robot.body, physicsClientId=robot.client)
    touching = {link for contact in contacts for link in contact[3:5]}
    assert not touching & {-1, *robot.arm_joints, robot.palm_link}  # base, arm links (a link's index is its joint's)
