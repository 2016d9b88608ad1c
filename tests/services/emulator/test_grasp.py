"""The hand closes on a 5 cm cube, the TorqueSwitch breaks away, the cube is lifted, and the wrist
F/T reads its weight; the model library's ball grasp holds the ball through a lift."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.model_library import load_object
from ait.robot import grasp_pose, load_description
from ait.services.emulator.service import EmulatorParams
from tests.fixtures.ik import grasp_ik
from tests.fixtures.services import JointHold
from tests.services.emulator.conftest import build_rig

DESCRIPTION = load_description()
CUBE = np.array([0.5, 0.0, 0.025])
# the model library's top grasp from the side the assistance takes from the neutral pose
GRASP = next(g for g in load_object("cube_50mm").grasps if g.name == "top_90")
LIFT_M = 0.15
GRAVITY = 9.81


def sim_control(op, name="", type_name="", position=(0, 0, 0), orientation=(0, 0, 0, 1), request_id=1):
    msg = msgs.sim_control_t()
    msg.op, msg.name, msg.type, msg.request_id = op, name, type_name, request_id
    msg.position, msg.orientation = list(position), list(orientation)
    return msg


def hand_command(mode: int, finger_value: float, effort: float = 1.0, spread_rad: float = 0.0) -> msgs.hand_command_t:
    """The three fingers in one mode, the spread held at ``spread_rad``."""
    msg = msgs.hand_command_t()
    msg.mode = [mode] * 3 + [msgs.hand_command_t.MODE_POSITION]
    msg.value = [finger_value] * 3 + [spread_rad]
    msg.max_effort = [effort] * 4
    return msg


@pytest.fixture(scope="module")
def holding():
    """The hand closed on a 5 cm cube at (0.5, 0, 0.025), and lifted by LIFT_M."""
    rig = build_rig(EmulatorParams(scene="empty", start_pose="neutral"), JointHold)
    hold = rig.others[0]
    rig.sim.publish("SIM_CONTROL", sim_control(msgs.sim_control_t.OP_SPAWN, "cube", "cube_50mm", CUBE))
    assert rig.last("SIM_EVENT").accepted, rig.last("SIM_EVENT").reason
    rig.sim.publish("HAND_COMMAND", hand_command(msgs.hand_command_t.MODE_POSITION, GRASP.preshape.f1_rad))
    hold.target = DESCRIPTION.arm.neutral_rad
    rig.sim.run_for(1.0)
    at_cube = grasp_ik(DESCRIPTION, grasp_at(CUBE), DESCRIPTION.arm.neutral_rad)
    above = grasp_ik(DESCRIPTION, grasp_at(CUBE + [0, 0, LIFT_M]), at_cube)
    move(rig, hold, DESCRIPTION.arm.neutral_rad, at_cube, seconds=3.0)
    rig.sim.publish("HAND_COMMAND", hand_command(msgs.hand_command_t.MODE_VELOCITY, 1.5))
    rig.sim.run_for(2.0)
    rig.closed = rig.last("HAND_STATE")
    rig.closed_at = np.array(rig.truth("cube").position)
    hold.payload_kg = load_object("cube_50mm").mass_kg
    move(rig, hold, at_cube, above, seconds=2.0)
    rig.sim.run_for(1.0)  # at rest
    yield rig
    rig.sim.close()


def grasp_at(object_position, grasp=GRASP) -> np.ndarray:
    """The grasp frame of ``grasp`` on an upright object at ``object_position``."""
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_quat(grasp.orientation).as_matrix()
    pose[:3, 3] = np.asarray(object_position) + grasp.position_m
    return pose


def move(rig, hold: JointHold, start: np.ndarray, end: np.ndarray, seconds: float) -> None:
    """Walks the joint controller's target from ``start`` to ``end``, then lets the arm settle."""
    for fraction in np.linspace(0, 1, round(seconds * 100)):
        hold.target = start + fraction * (end - start)
        rig.sim.run_for(0.01)
    rig.sim.run_for(0.3)


def test_the_fingers_break_away_around_the_cube_and_press_on_it(holding):
    closed = holding.closed
    assert any(closed.breakaway), f"no breakaway: inner {closed.inner}, outer {closed.outer}"
    # where the clutch slipped, the inner link stopped on the cube and the outer link went on past
    # the angle the gearing would have given it
    assert any(broke and outer > inner / 3 + 0.05
               for broke, inner, outer in zip(closed.breakaway, closed.inner, closed.outer))
    assert sum(closed.pad_force[1:]) > 1.0


def test_the_cube_is_held_while_the_arm_lifts_it(holding):
    cube = holding.truth("cube")
    assert cube.touching_hand and not cube.touching_table
    assert holding.closed_at[2] > CUBE[2]  # the closing fingers drew it up into the hand
    assert cube.position[2] == pytest.approx(holding.closed_at[2] + LIFT_M, abs=0.01)


def test_the_wrist_sensor_reads_the_cubes_weight_at_rest(holding):
    weight = load_object("cube_50mm").mass_kg * GRAVITY
    samples = holding.received["WAM_FT"][-250:]  # the last half second
    force_sensor = np.mean([s.force for s in samples], axis=0)
    q = np.array(holding.last("WAM_STATE").position)
    sensor2world = grasp_pose(DESCRIPTION, q)[:3, :3]  # the sensor's axes are the hand's, turned about z
    force_world = sensor2world @ Rotation.from_euler("z", -DESCRIPTION.hand.mount_yaw_rad).apply(force_sensor)
    assert np.linalg.norm(force_sensor) == pytest.approx(weight, rel=0.10)
    assert force_world[2] == pytest.approx(-weight, rel=0.10)  # the cube pulls down


def test_the_library_ball_grasp_holds_the_ball_through_a_lift():
    rig = build_rig(EmulatorParams(scene="arat_ball_75mm", start_pose="neutral"), JointHold)
    try:
        hold = rig.others[0]
        hold.target = DESCRIPTION.arm.neutral_rad
        rig.sim.run_for(0.1)
        ball = np.array(rig.truth("ball_75mm").position)
        grasp = next(g for g in load_object("ball_75mm").grasps if g.name == "top_0")
        shape = grasp.preshape
        rig.sim.publish("HAND_COMMAND", hand_command(msgs.hand_command_t.MODE_POSITION, shape.f1_rad,
                                                     spread_rad=shape.spread_rad))
        rig.sim.run_for(1.0)
        above = grasp_ik(DESCRIPTION, grasp_at(ball + [0, 0, 0.12], grasp), DESCRIPTION.arm.neutral_rad)
        at_ball = grasp_ik(DESCRIPTION, grasp_at(ball, grasp), above)
        lifted = grasp_ik(DESCRIPTION, grasp_at(ball + [0, 0, LIFT_M], grasp), at_ball)
        move(rig, hold, DESCRIPTION.arm.neutral_rad, above, seconds=2.0)
        move(rig, hold, above, at_ball, seconds=2.0)
        rig.sim.publish("HAND_COMMAND", hand_command(msgs.hand_command_t.MODE_VELOCITY, 1.5,
                                                     spread_rad=shape.spread_rad))
        rig.sim.run_for(2.0)
        hold.payload_kg = load_object("ball_75mm").mass_kg
        move(rig, hold, at_ball, lifted, seconds=2.0)
        held = rig.truth("ball_75mm")
        assert held.touching_hand and not held.touching_table
        assert held.position[2] > ball[2] + LIFT_M - 0.02
    finally:
        rig.sim.close()
