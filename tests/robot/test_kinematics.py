"""The DH model against poses worked out by hand, its derivatives against finite differences, and its
inertia against PyBullet's and the parallel-axis theorem."""

import numpy as np
import pybullet
import pytest
from scipy.spatial.transform import Rotation

from ait.robot.kinematics import (
    _model,
    elbow_position,
    flange_pose,
    grasp_pose,
    gravity_torques,
    jacobian,
    link_frames,
    mass_matrix,
    potential_energy,
)

J1_HEIGHT_M = 0.346
TOOL_M = 0.012 + 0.12  # flange to grasp frame: sensor, then the grasp height above the hand's face
G = 9.81


def _joints(**angles) -> np.ndarray:
    """q with the named joints (j1..j7) set and the others at zero."""
    q = np.zeros(7)
    for name, angle in angles.items():
        q[int(name[1:]) - 1] = angle
    return q


def _random_configurations(desc, count: int, seed: int) -> np.ndarray:
    limits = desc.arm.position_limits_rad
    return np.random.default_rng(seed).uniform(limits[:, 0], limits[:, 1], size=(count, 7))


def test_frame_0_is_the_j1_j2_frame_above_the_mounting_plate(desc):
    frames = link_frames(desc, np.zeros(7))
    assert frames.shape == (8, 4, 4)
    expected = np.eye(4)
    expected[2, 3] = J1_HEIGHT_M
    np.testing.assert_array_equal(frames[0], expected)


@pytest.mark.parametrize("q, flange_position, tool_axis", [
    (_joints(), (0, 0, J1_HEIGHT_M + 0.91), (0, 0, 1)),  # straight up
    (_joints(j2=np.pi / 2), (0.91, 0, J1_HEIGHT_M), (1, 0, 0)),  # horizontal along +x
    (_joints(j1=np.pi / 2, j2=np.pi / 2), (0, 0.91, J1_HEIGHT_M), (0, 1, 0)),  # turned to +y
    (_joints(j4=np.pi / 2), (0.045 + 0.3 + 0.06, 0, J1_HEIGHT_M + 0.55 + 0.045), (1, 0, 0)),  # forearm folded
], ids=["zero", "shoulder 90", "base yaw 90", "elbow 90"])
def test_flange_at_hand_computed_poses(desc, q, flange_position, tool_axis):
    pose = flange_pose(desc, q)
    np.testing.assert_allclose(pose[:3, 3], flange_position, atol=1e-12)
    np.testing.assert_allclose(pose[:3, 2], tool_axis, atol=1e-12)


def test_at_zero_every_frame_is_upright_and_the_grasp_frame_is_turned_a_quarter_about_z(desc):
    np.testing.assert_allclose(flange_pose(desc, np.zeros(7))[:3, :3], np.eye(3), atol=1e-12)
    grasp = grasp_pose(desc, np.zeros(7))
    np.testing.assert_allclose(grasp[:3, 3], [0, 0, J1_HEIGHT_M + 0.91 + TOOL_M], atol=1e-12)
    np.testing.assert_allclose(grasp[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)


@pytest.mark.parametrize("q, elbow", [
    (_joints(), (0.045, 0, J1_HEIGHT_M + 0.55)),
    (_joints(j4=np.pi / 2), (0.045, 0, J1_HEIGHT_M + 0.55)),  # J4 turns about the elbow
    (_joints(j2=np.pi / 2), (0.55, 0, J1_HEIGHT_M - 0.045)),
], ids=["zero", "elbow 90", "shoulder 90"])
def test_elbow_is_on_the_j4_axis(desc, q, elbow):
    np.testing.assert_allclose(elbow_position(desc, q), elbow, atol=1e-12)


@pytest.mark.parametrize("point, pose", [("grasp", grasp_pose), ("flange", flange_pose)])
def test_jacobian_equals_finite_differences_of_the_pose(desc, point, pose):
    step = 1e-6
    for q in _random_configurations(desc, 5, seed=1):
        numeric = np.zeros((6, 7))
        for j in range(7):
            dq = np.eye(7)[j] * step
            ahead, behind = pose(desc, q + dq), pose(desc, q - dq)
            numeric[:3, j] = (ahead[:3, 3] - behind[:3, 3]) / (2 * step)
            numeric[3:, j] = Rotation.from_matrix(ahead[:3, :3] @ behind[:3, :3].T).as_rotvec() / (2 * step)
        np.testing.assert_allclose(jacobian(desc, q, point), numeric, atol=1e-8)


def test_jacobian_refuses_an_unknown_point(desc):
    with pytest.raises(ValueError, match="elbow"):
        jacobian(desc, np.zeros(7), "elbow")


@pytest.mark.parametrize("payload_kg", [0.0, 1.5])
def test_gravity_torques_are_the_gradient_of_the_potential_energy(desc, payload_kg):
    step = 1e-6
    for q in _random_configurations(desc, 5, seed=2):
        numeric = [(potential_energy(desc, q + dq, payload_kg=payload_kg)
                    - potential_energy(desc, q - dq, payload_kg=payload_kg)) / (2 * step)
                   for dq in np.eye(7) * step]
        np.testing.assert_allclose(gravity_torques(desc, q, payload_kg=payload_kg), numeric, atol=1e-6)


def test_a_payload_on_the_outstretched_arm_loads_each_pitch_joint_by_weight_times_lever(desc):
    q = _joints(j2=np.pi / 2)  # along +x; J2, J4 and J6 turn about +y at x = 0, 0.55 and 0.85
    payload_kg, grasp_x = 1.5, 0.91 + TOOL_M
    extra = gravity_torques(desc, q, payload_kg=payload_kg) - gravity_torques(desc, q)
    weight = payload_kg * G
    np.testing.assert_allclose(extra, [0, -weight * grasp_x, 0, -weight * (grasp_x - 0.55), 0,
                                       -weight * (grasp_x - 0.85), 0], atol=1e-12)


def test_the_mass_matrix_is_pybullets_for_the_same_links_plus_the_drives(desc, robot):
    """PyBullet's own links, fingers open, without the drives the emulator adds onto them."""
    movable = [j for j in range(pybullet.getNumJoints(robot.body, physicsClientId=robot.client))
               if pybullet.getJointInfo(robot.body, j, physicsClientId=robot.client)[2] != pybullet.JOINT_FIXED]
    arm = [movable.index(joint) for joint in robot.arm_joints]
    for q in _random_configurations(desc, 5, seed=3):
        positions = np.zeros(len(movable))
        positions[arm] = q
        full = np.array(pybullet.calculateMassMatrix(robot.body, positions.tolist(), physicsClientId=robot.client))
        expected = full[np.ix_(arm, arm)] + np.diag(desc.arm.rotor_inertia_kg_m2)
        np.testing.assert_allclose(mass_matrix(desc, q), expected, atol=1e-9)


def test_j7s_inertia_is_the_tools_about_its_axis_and_a_payload_adds_m_r_squared(desc):
    """J7 turns only the last link (with the sensor and the hand): I_zz about its axis (parallel axis:
    the centre of mass's distance from it) plus its drive; a point payload on the axis adds nothing to
    J7 and m l^2 to J6, l its distance from J6's axis."""
    model = _model(desc)  # the lumped last link, as the model holds it
    mass, com = model.first_moments[-1, 3], model.first_moments[-1, :3] / model.first_moments[-1, 3]
    about_axis = model.inertias[-1][2, 2] + mass * (com[0] ** 2 + com[1] ** 2)
    q = _joints(j2=np.pi / 2)  # outstretched along +x: J6 about +y at x = 0.85, the grasp frame on the J7 axis
    assert mass_matrix(desc, q)[6, 6] == pytest.approx(about_axis + desc.arm.rotor_inertia_kg_m2[6], rel=1e-12)
    payload_kg = 1.5
    extra = mass_matrix(desc, q, payload_kg) - mass_matrix(desc, q)
    lever = 0.91 + TOOL_M - 0.85
    assert extra[6, 6] == pytest.approx(0.0, abs=1e-12)
    assert extra[5, 5] == pytest.approx(payload_kg * lever ** 2, rel=1e-9)


def test_a_wrong_number_of_joint_angles_is_refused(desc):
    with pytest.raises(ValueError, match="7 joint angles"):
        link_frames(desc, np.zeros(6))
