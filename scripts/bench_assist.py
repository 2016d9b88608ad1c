#!/usr/bin/env python3
"""Measures the assistance's step on this machine and prints the figures.

The assist service's USER_COMMAND handler in AIT mode (forward kinematics, goal posterior, capture
envelopes, arbitration, hand assistance, building SERVO_TARGET and ASSIST_STATUS), with 10 cans
of 8 grasps each on the table and the hand sweeping over them; p50 / p99 / max (target p99 < 1 ms).
The reach of an object's grasps (batched IK) is solved once per object pose: its first solve is
reported apart, since it falls on the cycle an object is first seen or has moved.

That scene is still and synthetic, so its steps run warm and seldom on the full path. The second
part runs a real lockstep ARAT block (5 cm cube, AIT, subject 1, OBJECTS from ground truth) for
``--arat-s`` simulated seconds and reports the handler's thread CPU time and that of its decision
(``Autonomy.decide``) alone: each command finds caches the emulator and the other services have
used since, as in the rig.

Usage: python scripts/bench_assist.py [--cycles 3000] [--arat-s 20]
"""

import argparse
import dataclasses
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from ait import msgs
from ait.model_library.objects import load_object
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from ait.study.runner import StudyConfig, block_rig, decoder_file
from services import load

Assist = load("assist")
ARAT_OBJECT = "cube_50mm"
N_OBJECTS = 10
OBJECT_TYPE = "soda_can"  # 8 grasps: from every 45 degrees round it
COMMAND_PERIOD_S = 0.02


class TimedAssist(Assist):
    durations: list[float] = []

    def on_command(self, msg, now):
        started = time.perf_counter()
        super().on_command(msg, now)
        self.durations.append(time.perf_counter() - started)


def objects(now: int) -> msgs.objects_t:
    out = msgs.objects_t()
    out.utime = out.frame_utime = now
    for i in range(N_OBJECTS):
        obj = msgs.detected_object_t()
        obj.track_id, obj.type, obj.score, obj.last_seen_utime = i, OBJECT_TYPE, 1.0, now
        angle = math.pi * (i / (N_OBJECTS - 1) - 0.5)
        obj.position = [0.35 + 0.25 * math.cos(angle), 0.35 * math.sin(angle), 0.06]
        obj.orientation = [0.0, 0.0, math.sin(0.1 * i), math.cos(0.1 * i)]
        out.objects.append(obj)
    out.num_objects = N_OBJECTS
    return out


def wam_state(now: int, t: float) -> msgs.wam_state_t:
    """The arm sweeping the hand over the table: J1 turning, J2 and J4 nodding."""
    state = msgs.wam_state_t()
    state.utime = now
    state.position = [0.6 * math.sin(0.5 * t), 0.9 + 0.2 * math.sin(t), 0.0, 1.9 + 0.3 * math.sin(0.7 * t),
                      0.0, 0.8, 0.0]
    state.safety = msgs.wam_state_t.SAFETY_ACTIVE
    return state


def measure(cycles: int) -> np.ndarray:
    TimedAssist.durations.clear()
    rig = RigConfig(services=(f"{__name__}:TimedAssist",), objects_from="none", seed=1)
    with compose(rig.updated({"assist": {"mode": "ait"}}, source="bench_assist")) as sim:
        sim.start()
        for i in range(cycles):
            t = i * COMMAND_PERIOD_S
            sim.publish("OBJECTS", objects(sim.now))
            sim.publish("ARM_STATE", wam_state(sim.now, t))
            command = msgs.user_command_t()
            command.utime, command.source = sim.now, "bench"
            command.velocity = [0.05 * math.cos(t), 0.05 * math.sin(t), -0.02]
            command.grasp_velocity = 0.0
            sim.publish("USER_COMMAND", command)
            sim.run_for(COMMAND_PERIOD_S)
    return np.array(TimedAssist.durations) * 1e3


class ThreadTimedAssist(Assist):
    """The assist service with each command's thread CPU time recorded, and its decision's."""

    handler: list[float] = []
    decisions: list[float] = []

    def start(self, now):
        super().start(now)
        decide = self.autonomy.decide

        def timed_decide(*args, **kwargs):
            started = time.thread_time()
            decision = decide(*args, **kwargs)
            self.decisions.append(time.thread_time() - started)
            return decision
        self.autonomy.decide = timed_decide

    def on_command(self, msg, now):
        started = time.thread_time()
        super().on_command(msg, now)
        self.handler.append(time.thread_time() - started)


def measure_arat(duration_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Thread CPU times (ms) of ``on_command`` and of ``decide``, through a lockstep ARAT block."""
    config = StudyConfig("arat", 1, modes=("ait",), trials=1, objects=(ARAT_OBJECT,), time_limit_s=duration_s + 10)
    with tempfile.TemporaryDirectory() as folder:
        rig = block_rig(config, ARAT_OBJECT, "ait", decoder_file(config.profile, config.seed, Path(folder)))
        timed = tuple(f"{__name__}:ThreadTimedAssist" if name == "assist" else name for name in rig.services)
        with compose(dataclasses.replace(rig, services=timed)) as sim:
            sim.run_for(duration_s)
    return np.array(ThreadTimedAssist.handler) * 1e3, np.array(ThreadTimedAssist.decisions) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cycles", type=int, default=3000)
    parser.add_argument("--arat-s", type=float, default=20.0, help="simulated seconds of the ARAT block")
    args = parser.parse_args()
    durations = measure(args.cycles)
    first, steady = durations[:N_OBJECTS + 1], durations[N_OBJECTS + 1:]
    p50, p99 = np.percentile(steady, [50, 99])
    grasps = len(load_object(OBJECT_TYPE).grasps)
    print(f"assist step, AIT, {N_OBJECTS} objects x {grasps} grasps, {len(steady)} cycles: p50 {p50:.3f} ms, "
          f"p99 {p99:.3f} ms, max {steady.max():.3f} ms (target p99 < 1 ms)")
    print(f"first cycles (reach of G*'s grasps solved once per object): max {first.max():.3f} ms")
    handler, decisions = measure_arat(args.arat_s)
    for what, times in (("on_command", handler), ("decide", decisions)):
        p50, p99 = np.percentile(times, [50, 99])
        print(f"lockstep ARAT ({ARAT_OBJECT}, AIT, {args.arat_s:g} s), {what}: {len(times)} commands, thread CPU "
              f"p50 {p50:.3f} ms, p99 {p99:.3f} ms")


if __name__ == "__main__":
    main()
