#!/usr/bin/env python3
"""Measures each type's validation on this machine (``ait.validation.validator``, which the runtime
calls for every message it receives and publishes) and prints us per call for every type.

Each message is a realistic one as it arrives from the bus (encoded and decoded by the runtime's
codecs, so fixed-size arrays are tuples where the compiled codecs make them so): the arm moving, the
hand half closed, a pose target, 192 neural channels, a 640 x 480 raw depth frame with a JPEG colour
image, and so on. The hot types (500 Hz, and HAND_STATE) come first.

Usage: python scripts/bench_validation.py [--repeat 7]
"""

import argparse
import math
import timeit

import numpy as np

from ait import msgs
from ait.runtime.codecs import codec
from ait.validation import validator

IDENTITY = (0.0, 0.0, 0.0, 1.0)
TILTED = (0.0, math.sin(0.3), 0.0, math.cos(0.3))


def _detected(track_id: int) -> msgs.detected_object_t:
    obj = msgs.detected_object_t()
    obj.track_id, obj.type, obj.score = track_id, "arat_cube_5cm", 0.9
    obj.position, obj.orientation = (0.6, 0.1 * track_id, 0.05), TILTED
    return obj


def _sim_object(i: int) -> msgs.sim_object_t:
    obj = msgs.sim_object_t()
    obj.name, obj.type = f"cube{i}", "arat_cube_5cm"
    obj.position, obj.orientation, obj.linear_velocity = (0.6, 0.1 * i, 0.05), TILTED, (0.0, 0.0, -0.01)
    return obj


def messages() -> dict[str, object]:
    """One realistic message of every type, as the runtime's codecs decode it."""
    rng = np.random.default_rng(0)
    m = {}
    state = msgs.wam_state_t()
    state.utime, state.command_utime = 1_000_000, 998_000
    state.position, state.velocity, state.torque = (list(rng.uniform(-1, 1, 7)) for _ in range(3))
    m["wam_state_t"] = state
    command = msgs.wam_command_t()
    command.utime, command.torque = 1_000_100, list(rng.uniform(-5, 5, 7))
    m["wam_command_t"] = command
    ft = msgs.wam_ft_t()
    ft.force, ft.torque = list(rng.uniform(-3, 3, 3)), list(rng.uniform(-0.3, 0.3, 3))
    m["wam_ft_t"] = ft
    hand = msgs.hand_state_t()
    hand.spread, hand.inner, hand.outer = 0.2, [1.0, 1.1, 0.9], [0.3, 0.4, 0.3]
    hand.breakaway, hand.pad_force = [False, False, True], [0.0, 1.5, 2.0, 0.7]
    m["hand_state_t"] = hand
    hand_command = msgs.hand_command_t()
    hand_command.mode = [msgs.hand_command_t.MODE_VELOCITY] * 3 + [msgs.hand_command_t.MODE_POSITION]
    hand_command.value, hand_command.max_effort = [0.5, 0.5, 0.5, 0.2], [0.8] * 4
    m["hand_command_t"] = hand_command
    target = msgs.servo_target_t()
    target.translation_mode = target.rotation_mode = msgs.servo_target_t.TARGET_POSE
    target.position, target.orientation = (0.6, 0.0, 0.3), TILTED
    target.linear_velocity, target.angular_velocity = (0.05, 0.0, -0.02), (0.0, 0.1, 0.0)
    target.max_linear_speed, target.max_angular_speed = 0.2, 0.8
    target.hand_mode, target.hand_preset = msgs.servo_target_t.HAND_PRESET, (1.0, 1.0, 1.0, 0.5)
    target.squeeze, target.compliance_profile = 0.3, "default"
    m["servo_target_t"] = target
    user = msgs.user_command_t()
    user.velocity, user.grasp_velocity, user.source = (0.05, -0.02, 0.01), 0.3, "decoder"
    m["user_command_t"] = user
    bins = msgs.neural_bins_t()
    bins.bin_width_us, bins.num_channels = 30000, 192
    bins.counts = rng.poisson(1.0, 192).astype("<i2").tobytes()
    bins.counts_size = len(bins.counts)
    m["neural_bins_t"] = bins
    frame = msgs.camera_rgbd_t()
    frame.width, frame.height, frame.fx, frame.fy, frame.cx, frame.cy = 640, 480, 525.0, 525.0, 320.0, 240.0
    frame.position, frame.orientation, frame.depth_scale = (0.0, 0.0, 1.2), TILTED, 0.001
    frame.depth = bytes(2 * 640 * 480)
    frame.color_encoding, frame.color = msgs.camera_rgbd_t.COLOR_JPEG, bytes(30_000)
    frame.depth_size, frame.color_size = len(frame.depth), len(frame.color)
    m["camera_rgbd_t"] = frame
    m["detected_object_t"] = _detected(1)
    objects = msgs.objects_t()
    objects.objects = [_detected(i) for i in range(5)]
    objects.num_objects = len(objects.objects)
    m["objects_t"] = objects
    m["sim_object_t"] = _sim_object(0)
    truth = msgs.sim_truth_t()
    truth.objects = [_sim_object(i) for i in range(5)]
    truth.num_objects = len(truth.objects)
    m["sim_truth_t"] = truth
    control = msgs.sim_control_t()
    control.op, control.name, control.type = msgs.sim_control_t.OP_SPAWN, "cube0", "arat_cube_5cm"
    control.position, control.orientation = (0.6, 0.0, 0.05), IDENTITY
    m["sim_control_t"] = control
    assist = msgs.assist_status_t()
    assist.mode, assist.num_goals = msgs.assist_status_t.MODE_AIT, 3
    assist.goal_track_id, assist.goal_probability = [1, 2, 3], [0.5, 0.3, 0.2]
    assist.alpha, assist.progress, assist.confidence = 0.4, 0.5, 0.7
    m["assist_status_t"] = assist
    task = msgs.task_t()
    task.action, task.object, task.destination, task.lift_height = msgs.task_t.ACTION_REACH, "cube0", (0.6, 0, 0), 0.1
    m["task_t"] = task
    event = msgs.trial_event_t()
    event.protocol, event.mode, event.object, event.elapsed_s = "arat", "ait", "cube0", 12.5
    m["trial_event_t"] = event
    beat = msgs.heartbeat_t()
    beat.name, beat.state, beat.uptime_s = "servo", msgs.heartbeat_t.STATE_RUNNING, 100.0
    stats = msgs.task_stats_t()
    stats.name, stats.target_hz, stats.achieved_hz = "step", 500.0, 499.9
    beat.tasks, beat.num_tasks = [stats], 1
    beat.metric_names, beat.metric_values = ["step_p50_ms", "step_p99_ms"], [0.2, 0.4]
    beat.num_metrics = 2
    m["heartbeat_t"] = beat
    m["sim_event_t"] = msgs.sim_event_t()
    return {name: codec(type(msg)).decode(codec(type(msg)).encode(msg)) for name, msg in m.items()}


def us_per_call(msg, repeat: int) -> float:
    check = validator(type(msg))
    check(msg)  # it must pass, and any per-type set-up is not timed
    number = 20_000 if len(getattr(msg, "depth", b"")) < 1000 else 2_000
    return min(timeit.repeat(lambda: check(msg), number=number, repeat=repeat)) / number * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="timeit repeats (the best is kept)")
    args = parser.parse_args()
    print("us per validation (best of repeats)")
    for name, msg in messages().items():
        print(f"  {name:18s} {us_per_call(msg, args.repeat):6.2f}")


if __name__ == "__main__":
    main()
