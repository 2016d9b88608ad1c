"""Each type's validation: a well-formed message passes, each kind of bad one fails for its reason."""

import math

import numpy as np
import pytest

from ait import msgs
from ait.validation import InvalidMessage, validate
from tests.messages.test_bindings import TYPES

IDENTITY = (0.0, 0.0, 0.0, 1.0)


def valid(msg_type):
    """The simplest well-formed message of a type: defaults, identity quaternions, sizes that match."""
    msg = msg_type()
    if "orientation" in msg.__slots__:
        msg.orientation = IDENTITY
    if msg_type is msgs.camera_rgbd_t:
        msg.width, msg.height, msg.fx, msg.fy, msg.depth_scale = 4, 3, 500.0, 500.0, 0.001
        msg.depth = bytes(2 * 12)
        msg.color = bytes(3 * 12)
        msg.depth_size, msg.color_size = len(msg.depth), len(msg.color)
    if msg_type is msgs.neural_bins_t:
        msg.num_channels, msg.bin_width_us = 3, 30000
        msg.counts = np.array([0, 2, 5], dtype="<i2").tobytes()
        msg.counts_size = len(msg.counts)
    if msg_type in (msgs.sim_object_t, msgs.heartbeat_t):
        msg.name = "x"
    if msg_type in (msgs.sim_object_t, msgs.detected_object_t):
        msg.type = "arat_cube_5cm"
    return msg


def _with(msg_type, **fields):
    msg = valid(msg_type)
    for name, value in fields.items():
        setattr(msg, name, value)
    return msg


def _objects(*track_ids):
    objects = [_with(msgs.detected_object_t, track_id=i) for i in track_ids]
    return _with(msgs.objects_t, num_objects=len(objects), objects=objects)


def _objects_at(*positions):
    objects = [_with(msgs.detected_object_t, track_id=i, position=p) for i, p in enumerate(positions)]
    return _with(msgs.objects_t, num_objects=len(objects), objects=objects)


@pytest.mark.parametrize("msg_type", TYPES, ids=lambda t: t.__name__)
def test_a_well_formed_message_passes(msg_type):
    validate(valid(msg_type))
    validate(msg_type.decode(valid(msg_type).encode()))


BAD = [
    (_with(msgs.wam_state_t, position=(0, 0, math.nan, 0, 0, 0, 0)), "non-finite position"),
    (_with(msgs.wam_state_t, safety=9), "unknown safety"),
    # finite but absurd: ten times the hardware's, or past every joint's range
    (_with(msgs.wam_state_t, position=(0, 0, 0, 0, 1e308, 0, 0)), "position out of range"),
    (_with(msgs.wam_state_t, position=(0, 0, 0, 0, -6.3, 0, 0)), "position out of range"),
    (_with(msgs.wam_state_t, velocity=(0, 26.0, 0, 0, 0, 0, 0)), "velocity out of range"),
    (_with(msgs.wam_state_t, torque=(0, -601.0, 0, 0, 0, 0, 0)), "torque out of range"),
    (_with(msgs.wam_command_t, torque=(0, 0, 0, math.inf, 0, 0, 0)), "non-finite torque"),
    (_with(msgs.wam_command_t, torque=(1e12, 0, 0, 0, 0, 0, 0)), "torque out of range"),
    (_with(msgs.wam_ft_t, force=(math.nan, 0, 0)), "non-finite force"),
    (_with(msgs.wam_ft_t, force=(0, 0, -2001.0)), "force out of range"),
    (_with(msgs.wam_ft_t, torque=(0, 250.0, 0)), "torque out of range"),
    (_with(msgs.hand_state_t, pad_force=(0, -1, 0, 0)), "negative pad_force"),
    (_with(msgs.hand_state_t, spread=4.0), "spread out of range"),
    (_with(msgs.hand_command_t, mode=(2, 0, 0, 0), value=(3.0, 0, 0, 0)), "position value out of range"),
    (_with(msgs.hand_command_t, mode=(1, 0, 0, 0), value=(-50.0, 0, 0, 0)), "velocity value out of range"),
    (_with(msgs.hand_command_t, mode=(7, 0, 0, 0)), "unknown mode"),
    (_with(msgs.hand_command_t, max_effort=(0, 0, 1.5, 0)), "max_effort out of range"),
    (_with(msgs.sim_object_t, orientation=(0, 0, 0, 2)), "orientation not a unit quaternion"),
    (_with(msgs.sim_object_t, name=""), "empty name"),
    (_with(msgs.sim_truth_t, num_objects=1, objects=[_with(msgs.sim_object_t, position=(0, math.nan, 0))]),
     "non-finite position"),
    (_with(msgs.sim_control_t, op=9), "unknown op"),
    (_with(msgs.sim_control_t, op=msgs.sim_control_t.OP_SPAWN, name="a", type=""), "empty type"),
    (_with(msgs.sim_control_t, op=msgs.sim_control_t.OP_PLACE, name="a", orientation=(0, 0, 0, 0)),
     "orientation not a unit quaternion"),
    (_with(msgs.sim_control_t, op=msgs.sim_control_t.OP_REMOVE), "empty name"),
    (_with(msgs.camera_rgbd_t, depth_size=10, depth=bytes(10)), "depth_size does not match width x height"),
    (_with(msgs.camera_rgbd_t, fx=math.nan), "non-finite fx"),
    (_with(msgs.camera_rgbd_t, fy=0.0), "focal length not positive"),
    (_with(msgs.camera_rgbd_t, width=0), "empty image"),
    (_with(msgs.neural_bins_t, counts=np.array([0, -1, 5], dtype="<i2").tobytes()), "negative counts"),
    (_with(msgs.neural_bins_t, counts_size=4, counts=bytes(4)), "counts_size does not match num_channels"),
    (_with(msgs.neural_bins_t, bin_width_us=0), "bin_width_us not positive"),
    (_with(msgs.user_command_t, velocity=(3.0, 0, 0)), "velocity too large"),
    (_with(msgs.user_command_t, grasp_velocity=1.5), "grasp_velocity out of range"),
    (_with(msgs.detected_object_t, score=1.2), "score out of range"),
    (_with(msgs.detected_object_t, track_id=-1), "negative track_id"),
    (_objects(3, 3), "duplicate track_id"),
    (_with(msgs.servo_target_t, rotation_mode=2, orientation=(0, 0, 0, 0)), "orientation not a unit quaternion"),
    (_with(msgs.servo_target_t, translation_mode=2, max_linear_speed=0.0), "max_linear_speed not positive"),
    (_with(msgs.servo_target_t, translation_mode=5), "unknown translation_mode"),
    (_with(msgs.servo_target_t, linear_velocity=(0, 0, 5.0)), "linear_velocity too large"),
    (_with(msgs.servo_target_t, hand_mode=2, hand_preset=(0, 0, 0, 4.0)), "hand_preset out of range"),
    (_with(msgs.servo_target_t, squeeze=-0.1), "squeeze out of range"),
    (_with(msgs.assist_status_t, alpha=1.1), "alpha out of range"),
    (_with(msgs.assist_status_t, num_goals=2, goal_track_id=[1, 2], goal_probability=[0.5, 0.6]),
     "goal_probability does not sum to 1"),
    (_with(msgs.assist_status_t, mode=3), "unknown mode"),
    (_with(msgs.task_t, action=42), "unknown action"),
    (_with(msgs.task_t, lift_height=-0.1), "negative lift_height"),
    (_with(msgs.trial_event_t, event=99), "unknown event"),
    (_with(msgs.heartbeat_t, state=8), "unknown state"),
    (_with(msgs.heartbeat_t, name="../../etc/passwd"), "name not a service name"),
    (_with(msgs.heartbeat_t, name="Servo"), "name not a service name"),
    (_with(msgs.heartbeat_t, name=""), "name not a service name"),
    (_with(msgs.heartbeat_t, detail="x" * 4097), "detail too long"),
    (_with(msgs.heartbeat_t, num_metrics=1, metric_names=["m" * 5000], metric_values=[0.0]), "metric_names too long"),
    (_with(msgs.sim_control_t, op=msgs.sim_control_t.OP_REMOVE, name="x" * 5000), "name too long"),
    (_with(msgs.heartbeat_t, num_metrics=1, metric_names=["x_ms"], metric_values=[math.nan]),
     "non-finite metric_values"),
    # positions: a pose for the arm within its reach (1.5 m of its base), what is seen or placed within
    # the lab (10 m)
    (_with(msgs.servo_target_t, translation_mode=2, max_linear_speed=0.1, position=(1.2, 0.0, 0.91)),
     "position out of reach"),  # 1.506 m
    (_with(msgs.task_t, action=msgs.task_t.ACTION_TRANSPORT, destination=(0.0, -1.6, 0.0)), "destination out of reach"),
    (_with(msgs.task_t, action=msgs.task_t.ACTION_REACH, destination=(1e308, 1e308, 0.0)), "destination out of reach"),
    (_with(msgs.detected_object_t, position=(6.0, 8.0, 0.1)), "position outside the scene"),  # 10.0005 m
    (_objects_at((0.5, 0, 0), (0, 0, -11.0)), "position outside the scene"),
    (_with(msgs.camera_rgbd_t, position=(0.0, 0.0, 1e6)), "position outside the scene"),
    (_with(msgs.sim_control_t, op=msgs.sim_control_t.OP_SPAWN, name="a", type="b", position=(20.0, 0, 0)),
     "position outside the scene"),
]


def test_positions_within_reach_or_the_scene_pass_and_only_a_pose_s_position_counts():
    validate(_with(msgs.servo_target_t, translation_mode=2, max_linear_speed=0.1, position=(1.2, 0.0, 0.9)))  # 1.5 m
    validate(_with(msgs.servo_target_t, position=(9.0, 0.0, 0.0)))  # a velocity target: its position unused
    validate(_with(msgs.task_t, action=msgs.task_t.ACTION_GRASP_LIFT, destination=(9.0, 0.0, 0.0)))
    validate(_objects_at((6.0, 7.9, 0.1)))  # 9.92 m: far, but in the lab
    validate(_with(msgs.sim_truth_t, num_objects=1, objects=[_with(msgs.sim_object_t, position=(0, 0, -500.0))]))


@pytest.mark.parametrize("msg, reason", BAD, ids=[reason for _, reason in BAD])
def test_a_bad_message_is_refused_with_its_reason(msg, reason):
    with pytest.raises(InvalidMessage) as refused:
        validate(msg)
    assert refused.value.reason == reason
    # the same holds for what arrives over the wire
    with pytest.raises(InvalidMessage, match=reason):
        validate(type(msg).decode(msg.encode()))


def test_sizes_that_do_not_match_their_arrays_are_refused_before_encoding():
    bad = _with(msgs.assist_status_t, num_goals=2, goal_track_id=[1], goal_probability=[0.5, 0.5])
    with pytest.raises(InvalidMessage, match="length of goal_track_id"):
        validate(bad)


def test_the_arm_at_the_ends_of_its_ranges_passes():
    """The plausible ranges are wide of the hardware's: a WAM at its joint limits, its speed limits
    and its motors' torques is a message to act on."""
    validate(_with(msgs.wam_state_t, position=(-2.6, 2.0, 2.8, 3.14, -4.76, 1.6, -3.0), velocity=(2.5,) * 7,
                   torque=(30.0, 60.0, 30.0, 30.0, 10.0, 10.0, 6.0)))
    validate(_with(msgs.wam_command_t, torque=(-30.0, -60.0, -30.0, -30.0, -10.0, -10.0, -6.0)))
    validate(_with(msgs.wam_ft_t, force=(160.0, -160.0, 160.0), torque=(20.0, -20.0, 20.0)))
