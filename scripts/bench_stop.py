#!/usr/bin/env python3
"""Measures how the servo's deadman stops the hand when the targets stop coming (a dead assist,
decoder, subject or teleop), in lockstep with the emulator, and prints the figures.

For each of seven directions and two speeds, the hand follows a velocity target for 1.2 s (targets
every 20 ms, as the assist sends them), then the targets stop. Per case: the time from the last
target to the first sample from which the hand stays below 1 cm/s for 0.3 s (as ``ait rig chaos``
measures it), when the servo's reference came to rest, the path after the last target, and the
overshoot: how far the hand came back toward where it was going from, which is zero for a stop
without oscillation. The real-time figure, from the kill of a service, is ``ait rig chaos``'s.

Usage: python scripts/bench_stop.py [--set servo.key=value ...]
"""

import argparse

import numpy as np

from ait import msgs
from ait.launcher.chaos import speeds, time_to_stop_s
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose

TARGET_PERIOD_S = 0.02
DIRECTIONS = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1), (1, 1, 0))
SPEEDS_M_S = (0.08, 0.15)
WATCH_S = 1.2


def target(velocity, now: int) -> msgs.servo_target_t:
    msg = msgs.servo_target_t()
    msg.utime = msg.cause_utime = now
    msg.translation_mode, msg.rotation_mode = msg.TARGET_VELOCITY, msg.TARGET_HOLD
    msg.position, msg.orientation = [0.0] * 3, [0.0, 0.0, 0.0, 1.0]
    msg.linear_velocity, msg.angular_velocity = list(velocity), [0.0] * 3
    msg.max_linear_speed, msg.max_angular_speed = 0.2, 1.0
    msg.hand_mode, msg.hand_preset, msg.compliance_profile = msg.HAND_KEEP, [0.0] * 4, "free"
    return msg


def stop_case(rig: RigConfig, velocity: np.ndarray) -> dict:
    description = load_description()
    states: list[msgs.wam_state_t] = []
    with compose(rig) as sim:
        servo = sim.service("servo")
        sim.tap("WAM_STATE", lambda _channel, data, now: states.append(msgs.wam_state_t.decode(data)))
        sim.start()
        for moving in [False] * 15 + [True] * round(1.2 / TARGET_PERIOD_S):
            sim.publish("SERVO_TARGET", target(velocity if moving else np.zeros(3), sim.now))
            sim.run_for(TARGET_PERIOD_S)
        last_us, rest_us = sim.now - round(TARGET_PERIOD_S * 1e6), None
        while sim.now < last_us + WATCH_S * 1e6:
            sim.run_for(0.002)
            if rest_us is None and not np.any(servo.qd_command):
                rest_us = sim.now
    t_us = np.array([state.utime for state in states])
    hand = np.array([grasp_pose(description, state.position)[:3, 3] for state in states])
    after = t_us >= last_us
    travel = hand[after] - hand[after][0]
    along = travel @ velocity / np.linalg.norm(velocity)
    return dict(stop_s=time_to_stop_s(t_us, speeds(t_us, hand), last_us), rest_s=(rest_us - last_us) / 1e6,
                path_m=float(np.linalg.norm(np.diff(hand[after], axis=0), axis=1).sum()),
                overshoot_m=float(along.max() - along[-1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", action="append", default=[], metavar="SERVICE.KEY=VALUE")
    args = parser.parse_args()
    rig = RigConfig.load(None, ["emulator.start_pose=neutral", *args.set],
                         RigConfig(services=("emulator", "servo"), objects_from="none"))
    print(f"deadman {rig.params_of('servo').deadman_timeout_s * 1e3:.0f} ms; from the last target:")
    stops = []
    for direction in DIRECTIONS:
        for speed in SPEEDS_M_S:
            case = stop_case(rig, speed * np.array(direction) / np.linalg.norm(direction))
            stops.append(np.inf if case["stop_s"] is None else case["stop_s"])
            stop = "never" if case["stop_s"] is None else f"{case['stop_s'] * 1e3:4.0f} ms"
            print(f"  {str(direction):12} {speed * 100:4.0f} cm/s: below 1 cm/s after {stop}, reference at rest "
                  f"after {case['rest_s'] * 1e3:4.0f} ms, path {case['path_m'] * 1e3:5.1f} mm, "
                  f"overshoot {case['overshoot_m'] * 1e3:4.1f} mm")
    print(f"stop p50 {np.median(stops) * 1e3:.0f} ms, max {max(stops) * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
