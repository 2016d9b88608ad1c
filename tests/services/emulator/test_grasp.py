"""The hand closes on a 5 cm cube, the TorqueSwitch breaks away, the cube is lifted, and the wrist
F/T reads its weight; the model library's ball grasp and small-cube pinch hold through a lift."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.model_library import load_object
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose
from services.assist.hand_assist import HandAssist, preset_of
from services.emulator.service import EmulatorParams
from services.servo.hand import hand_motors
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


def servo_hand(grasp, mode: int) -> msgs.hand_command_t:
    """The servo's hand command for the assistance's preshape (HAND_PRESET) or the user's full
    close (HAND_VELOCITY) at ``grasp``."""
    target = msgs.servo_target_t()
    target.hand_mode, target.hand_velocity, target.hand_preset = mode, 1.0, list(preset_of(grasp))
    target.hand_finger_still = list(grasp.still_fingers)
    return hand_command_of(target)


def hand_command_of(target: msgs.servo_target_t) -> msgs.hand_command_t:
    """The HAND_COMMAND the servo sends for this target's hand fields."""
    motors = hand_motors(target, DESCRIPTION.hand.inner.velocity_rad_s)
    msg = msgs.hand_command_t()
    msg.mode, msg.value, msg.max_effort = motors.modes, motors.values, motors.efforts
    return msg


def lifted_with_library_grasp(object_name: str, grasp_name: str, offset_m=(0.0, 0.0, 0.0)):
    """The object of an ARAT scene after the library's grasp, taken ``offset_m`` off its pose, closed
    the way the servo closes the hand and lifted by LIFT_M: its height at the start, and its truth."""
    rig = build_rig(EmulatorParams(scene=f"arat_{object_name}", start_pose="neutral"), JointHold)
    try:
        hold = rig.others[0]
        hold.target = DESCRIPTION.arm.neutral_rad
        rig.sim.run_for(0.1)
        start = np.array(rig.truth(object_name).position)
        at = start + offset_m
        grasp = next(g for g in load_object(object_name).grasps if g.name == grasp_name)
        rig.sim.publish("HAND_COMMAND", servo_hand(grasp, msgs.servo_target_t.HAND_PRESET))
        rig.sim.run_for(1.0)
        above = grasp_ik(DESCRIPTION, grasp_at(at + [0, 0, 0.12], grasp), DESCRIPTION.arm.neutral_rad)
        at_grasp = grasp_ik(DESCRIPTION, grasp_at(at, grasp), above)
        lifted = grasp_ik(DESCRIPTION, grasp_at(at + [0, 0, LIFT_M], grasp), at_grasp)
        move(rig, hold, DESCRIPTION.arm.neutral_rad, above, seconds=2.0)
        move(rig, hold, above, at_grasp, seconds=2.0)
        rig.sim.publish("HAND_COMMAND", servo_hand(grasp, msgs.servo_target_t.HAND_VELOCITY))
        rig.sim.run_for(2.0)
        if grasp.pinch:
            assert rig.last("HAND_STATE").inner[2] < 0.05, "a pinch leaves the thumb open"
        hold.payload_kg = load_object(object_name).mass_kg
        move(rig, hold, at_grasp, lifted, seconds=2.0)
        return start[2], rig.truth(object_name)
    finally:
        rig.sim.close()


def test_the_library_ball_grasp_holds_the_ball_through_a_lift():
    start_z, held = lifted_with_library_grasp("ball_75mm", "top_0")
    assert held.touching_hand and not held.touching_table
    assert held.position[2] > start_z + LIFT_M - 0.02


@pytest.mark.parametrize("offset_m", [(0.0, 0.0, 0.0), (0.01, 0.0, 0.0), (-0.01, 0.005, 0.0)])
def test_the_library_pinch_holds_the_small_cube_through_a_lift_from_off_centre(offset_m):
    """F1 and F2 pinch it; closed against the thumb, the cube slipped between them."""
    start_z, held = lifted_with_library_grasp("cube_25mm", "top_0", offset_m)
    assert held.touching_hand and not held.touching_table
    assert held.position[2] > start_z + LIFT_M - 0.02


def assist_hand(action) -> msgs.hand_command_t:
    """The servo's hand command for a hand assistance action."""
    target = msgs.servo_target_t()
    target.hand_mode, target.hand_velocity, target.squeeze = action.mode, action.velocity, action.squeeze
    target.hand_preset, target.hand_finger_still = list(action.preset), list(action.still)
    return hand_command_of(target)


@pytest.mark.parametrize("offset_m", [(0.02, 0.0, 0.0), (0.0, -0.015, 0.0)])
def test_the_assistances_pinch_hold_carries_the_small_cube_from_well_off_centre(offset_m):
    """Closed 2 cm off along the pinch or 1.5 cm across it and squeezed by effort, the cube drifted out
    as it was carried; held by position (HandAssist), it stays in the hand through a wobbly carry."""
    rig = build_rig(EmulatorParams(scene="arat_cube_25mm", start_pose="neutral"), JointHold)
    try:
        hold, hand = rig.others[0], HandAssist()
        hold.target = DESCRIPTION.arm.neutral_rad
        rig.sim.run_for(0.1)
        at = np.array(rig.truth("cube_25mm").position) + offset_m
        pinch = load_object("cube_25mm").grasps[0]
        rig.sim.publish("HAND_COMMAND", assist_hand(hand.update(0.0, pinch, 0.1, False, True, 0.02)))
        rig.sim.run_for(1.0)
        above = grasp_ik(DESCRIPTION, grasp_at(at + [0, 0, 0.12], pinch), DESCRIPTION.arm.neutral_rad)
        q = grasp_ik(DESCRIPTION, grasp_at(at, pinch), above)
        move(rig, hold, DESCRIPTION.arm.neutral_rad, above, seconds=2.0)
        move(rig, hold, above, q, seconds=2.0)
        rig.sim.publish("HAND_COMMAND", assist_hand(hand.update(1.0, pinch, 0.0, False, True, 0.02)))
        rig.sim.run_for(1.0)
        gripped = hand.update(1.0, pinch, 0.0, True, False, 0.02, inner_rad=tuple(rig.last("HAND_STATE").inner))
        assert gripped.mode == msgs.servo_target_t.HAND_PRESET
        rig.sim.publish("HAND_COMMAND", assist_hand(gripped))
        hold.payload_kg = load_object("cube_25mm").mass_kg
        start, end = at.copy(), at + [0.0, -0.3, 0.15]
        for f in np.linspace(0.0, 1.0, 300):  # 3 s, with a 1 cm wobble at about 4 Hz
            wobble = 0.01 * np.array([np.sin(80 * f), np.cos(62 * f), 0.5 * np.sin(46 * f)])
            q = grasp_ik(DESCRIPTION, grasp_at(start + f * (end - start) + wobble, pinch), q)
            hold.target = q
            rig.sim.run_for(0.01)
        rig.sim.run_for(0.5)
        carried = rig.truth("cube_25mm")
        assert carried.touching_hand and not carried.touching_table
        assert carried.position[1] < at[1] - 0.25 and carried.position[2] > at[2] + 0.1
    finally:
        rig.sim.close()
