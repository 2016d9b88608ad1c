"""Assist in direct control, driving the servo and the emulated WAM (lockstep, real PyBullet)."""

import math

import numpy as np
import pytest

from ait import msgs
from ait.robot.kinematics import grasp_pose
from ait.runtime import Lockstep, ParamError
from services.assist import Assist
from services.assist.params import AssistParams
from services.servo.task_space import rotation_error
from tests.services.servo.conftest import DESCRIPTION, grasp

COMMAND_PERIOD_S = 0.02


def user_command(now: int, velocity=(0.0, 0.0, 0.0), grasp_velocity=0.0) -> msgs.user_command_t:
    msg = msgs.user_command_t()
    msg.utime, msg.velocity, msg.grasp_velocity, msg.source = now, velocity, grasp_velocity, "test"
    return msg


def drive(rig, seconds: float, **command) -> None:
    for _ in range(round(seconds / COMMAND_PERIOD_S)):
        rig.sim.publish("USER_COMMAND", user_command(rig.sim.now, **command))
        rig.sim.run_for(COMMAND_PERIOD_S)


def test_the_users_velocity_moves_the_hand_with_the_wrist_held_and_the_grasp_closes(assist_rig):
    rig = assist_rig()
    drive(rig, 0.3)
    start = grasp(rig.last())[:3, 3]
    drive(rig, 2.0, velocity=(0.0, 0.1, 0.0), grasp_velocity=0.5)
    np.testing.assert_allclose(grasp(rig.last())[:3, 3] - start, [0.0, 0.2, 0.0], atol=0.02)
    neutral = grasp_pose(DESCRIPTION, DESCRIPTION.arm.neutral_rad)[:3, :3]
    assert math.degrees(np.linalg.norm(rotation_error(neutral, grasp(rig.last())[:3, :3]))) < 2.0
    assert min(rig.last("HAND_STATE").inner) > 0.3, "the grasp velocity closes the fingers"


def test_a_refused_command_sends_no_target_and_silence_lets_the_deadman_stop_the_arm(assist_rig):
    rig = assist_rig()
    targets = []
    rig.sim.tap("SERVO_TARGET", lambda channel, data, now: targets.append(msgs.servo_target_t.decode(data)))
    drive(rig, 0.5, velocity=(0.1, 0.0, 0.0))
    sent = len(targets)
    rig.sim.publish("USER_COMMAND", user_command(rig.sim.now, velocity=(math.nan, 0.0, 0.0)))
    rig.sim.publish("USER_COMMAND", user_command(rig.sim.now, velocity=(5.0, 0.0, 0.0)))
    rig.sim.run_for(1.0)  # the deadman's stop, and the drives' inertia settled
    assert len(targets) == sent
    assert sum(rig.sim.hosts[-1].rejects.values()) == 2
    hand_speed = np.linalg.norm(grasp(rig.last())[:3, 3] - grasp(rig.states[-51])[:3, 3]) / 0.1
    assert hand_speed < 0.01, "stopped and holding"


@pytest.mark.parametrize("values, message", [
    ({"mode": "shared"}, "mode: 'shared' is not one of dc, ait"),
    ({"max_angular_speed": 0.0}, "max_angular_speed: must be positive"),
    ({"steady_reports": 0}, "steady_reports: must be at least 1"),
    ({"moved_m": -0.01}, "moved_m: must be positive"),
    ({"alpha_min": 1.0}, r"alpha_min: must be in \(0, 1\)"),
    ({"release_area_lower_m": (0.5, 0.0, 0.0), "release_area_upper_m": (0.4, 0.1, 0.1)},
     "release_area_lower_m: .* is above its upper corner"),
])
def test_bad_parameters_are_refused_with_their_key(values, message):
    with pytest.raises(ParamError, match=message):
        AssistParams(**values)


def test_a_wrist_pose_the_robot_lacks_is_refused_at_start():
    with Lockstep() as sim:
        sim.add(Assist, AssistParams(wrist_pose="upside_down"))
        with pytest.raises(ParamError, match="assist.wrist_pose: 'upside_down' is not one of home, neutral"):
            sim.start()


def objects_message(now: int, stale: bool) -> msgs.objects_t:
    cube = msgs.detected_object_t()
    cube.track_id, cube.type, cube.score, cube.last_seen_utime = 3, "cube_50mm", 1.0, now
    cube.position, cube.orientation = [0.52, 0.0, 0.025], [0.0, 0.0, 0.0, 1.0]
    msg = msgs.objects_t()
    msg.utime = msg.frame_utime = now
    msg.stale, msg.objects, msg.num_objects = stale, [cube], 1
    return msg


@pytest.mark.parametrize("stale", [False, True])
def test_stale_objects_give_no_assistance_and_fresh_ones_do(assist_rig, stale):
    rig = assist_rig(AssistParams(mode="ait"))
    statuses, targets = [], []
    rig.sim.tap("ASSIST_STATUS", lambda channel, data, now: statuses.append(msgs.assist_status_t.decode(data)))
    rig.sim.tap("SERVO_TARGET", lambda channel, data, now: targets.append(msgs.servo_target_t.decode(data)))
    rig.sim.run_for(0.1)
    for _ in range(round(3.5 / COMMAND_PERIOD_S)):  # the hand to 7 cm above the top grasp: inside its envelope
        rig.sim.publish("OBJECTS", objects_message(rig.sim.now, stale))
        hand = grasp(rig.last())[:3, 3]
        rig.sim.publish("USER_COMMAND", user_command(rig.sim.now, velocity=np.clip(
            2.0 * (np.array([0.52, 0.0, 0.125]) - hand), -0.1, 0.1)))
        rig.sim.run_for(COMMAND_PERIOD_S)
    assert all(s.mode == msgs.assist_status_t.MODE_AIT for s in statuses)
    if stale:
        assert all(s.num_goals == 0 and s.alpha == 1.0 for s in statuses), "never motion toward a phantom"
        assert all(t.translation_mode == msgs.servo_target_t.TARGET_VELOCITY for t in targets)
    else:
        assert statuses[-1].chosen_track_id == 3 and statuses[-1].in_envelope and statuses[-1].alpha < 1.0
        assert targets[-1].translation_mode == msgs.servo_target_t.TARGET_POSE
