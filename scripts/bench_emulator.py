#!/usr/bin/env python3
"""Measures the emulator on this machine and prints the figures.

1. Lockstep, full ARAT scene (table, platform, 5 cm cube): wall time of the 500 Hz step task
   (physics, hand drives, WAM_STATE and WAM_FT built, validated, encoded and published), p50/p99,
   PyBullet's stepSimulation's share of it, and the real-time factor. The HAND_STATE and SIM_TRUTH
   tasks (50 Hz) are timed apart.
2. Real time: `ait run emulator` as its own process for --seconds, on a private LCM URL: WAM_STATE
   rate as a listener counts it, and from the emulator's heartbeats the step task's compute time
   and lateness and the process's CPU time (`cpu_share`, 1.0 = one core).

By default the arm is idle (no controller: the motors are shorted and damp it). With --servo the
servo runs beside it (in lockstep in the same rig, in real time as `ait run servo`), holding the arm
with WAM_COMMAND at 500 Hz as in the full rig: the motors active, and a command to decode for every
step.

Usage: python scripts/bench_emulator.py [--seconds 60] [--servo]
"""

import argparse
import os
import random
import subprocess
import sys
import time
from pathlib import Path

import lcm
import numpy as np
import pybullet

from ait import msgs
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from services import load

AIT = str(Path(sys.executable).with_name("ait"))
SCENE, START_POSE = "arat_cube_50mm", "neutral"


TIMINGS = {"step": [], "physics": [], "publish_hand": [], "publish_truth": []}  # ms of the last run
_physics_s = [0.0]  # stepSimulation's share of the task being timed


class TimedEmulator(load("emulator")):
    """The emulator with each task timed, and stepSimulation's part of the step."""

    def _timed(self, name: str, task, now: int, dt: float) -> None:
        _physics_s[0] = 0.0
        started = time.perf_counter()
        task(now, dt)
        TIMINGS[name].append(time.perf_counter() - started)
        if name == "step":
            TIMINGS["physics"].append(_physics_s[0])

    def step(self, now, dt):
        self._timed("step", super().step, now, dt)

    def publish_hand(self, now, dt):
        self._timed("publish_hand", super().publish_hand, now, dt)

    def publish_truth(self, now, dt):
        self._timed("publish_truth", super().publish_truth, now, dt)


def lockstep_steps(steps: int = 5000, servo: bool = False) -> dict:
    step_simulation = pybullet.stepSimulation

    def timed_step_simulation(**kwargs):
        started = time.perf_counter()
        step_simulation(**kwargs)
        _physics_s[0] += time.perf_counter() - started

    services = (f"{__name__}:TimedEmulator", *(("servo",) if servo else ()))
    rig = RigConfig(services=services, objects_from="none").updated(
        {"emulator": {"scene": SCENE, "start_pose": START_POSE}}, "bench_emulator")
    pybullet.stepSimulation = timed_step_simulation
    try:
        with compose(rig) as sim:
            sim.run_for(0.1)
            for values in TIMINGS.values():
                values.clear()
            started = time.perf_counter()
            sim.run_for(steps * 0.002)
            wall = time.perf_counter() - started
    finally:
        pybullet.stepSimulation = step_simulation
    out = {name: np.array(values) * 1e3 for name, values in TIMINGS.items()}
    out["real_time_factor"] = steps * 0.002 / wall
    return out


def realtime(seconds: float, servo: bool = False) -> dict:
    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    env = {**os.environ, "LCM_DEFAULT_URL": url}
    processes = [subprocess.Popen([AIT, "run", "emulator", "--set", f"scene={SCENE}", "--set",
                                   f"start_pose={START_POSE}"], env=env, stderr=subprocess.DEVNULL)]
    if servo:
        processes.append(subprocess.Popen([AIT, "run", "servo"], env=env, stderr=subprocess.DEVNULL))
    lc = lcm.LCM(url)
    states, beats = [], []
    lc.subscribe("WAM_STATE", lambda channel, data: states.append(time.monotonic()))
    lc.subscribe("HEARTBEAT", lambda channel, data: beats.append(msgs.heartbeat_t.decode(data)))
    try:
        while not states:  # start-up: imports, PyBullet, the scene
            lc.handle_timeout(100)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            lc.handle_timeout(100)
    finally:
        for process in processes:
            process.terminate()
        for process in processes:
            process.wait()
    emulator = [b for b in beats if b.name == "emulator" and b.tasks and b.uptime_s > 3]
    windows = [b.tasks[0] for b in emulator]
    cpu = [dict(zip(b.metric_names, b.metric_values))["cpu_share"] for b in emulator]
    return {
        "rate_hz": (len(states) - 1) / (states[-1] - states[0]),
        "lateness_p50_us": np.median([w.lateness_p50_s for w in windows]) * 1e6,
        "lateness_p99_us": np.median([w.lateness_p99_s for w in windows]) * 1e6,
        "lateness_p99_worst_us": max(w.lateness_p99_s for w in windows) * 1e6,
        "duration_p50_us": np.median([w.duration_p50_s for w in windows]) * 1e6,
        "duration_p99_us": np.median([w.duration_p99_s for w in windows]) * 1e6,
        "cpu_share": float(np.median(cpu)),
        "cpu_share_max": max(cpu),
        "overruns": windows[-1].overruns - windows[0].overruns,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="length of the real-time run")
    parser.add_argument("--servo", action="store_true", help="the servo beside it, holding the arm")
    args = parser.parse_args()
    arm = "held by the servo" if args.servo else "idle"
    ls = lockstep_steps(servo=args.servo)
    p50, p99 = np.percentile(ls["step"], [50, 99])
    print(f"lockstep, ARAT scene, arm {arm}, 5000 steps of 2 ms")
    print(f"  step  p50 {p50:.3f} ms   p99 {p99:.3f} ms   (stepSimulation p50 {np.median(ls['physics']):.3f} ms)"
          f"   real-time factor {ls['real_time_factor']:.1f}x")
    print(f"  50 Hz tasks p50: HAND_STATE {np.median(ls['publish_hand']):.3f} ms   "
          f"SIM_TRUTH {np.median(ls['publish_truth']):.3f} ms")
    rt = realtime(args.seconds, servo=args.servo)
    print(f"real time, arm {arm}, {args.seconds:g} s")
    print(f"  WAM_STATE {rt['rate_hz']:.1f} Hz   step compute p50 {rt['duration_p50_us']:.0f} us   "
          f"p99 {rt['duration_p99_us']:.0f} us   overruns {rt['overruns']}")
    print(f"  step lateness p50 {rt['lateness_p50_us']:.0f} us   p99 {rt['lateness_p99_us']:.0f} us "
          f"(worst 1-s window {rt['lateness_p99_worst_us']:.0f} us)")
    print(f"  emulator process CPU {rt['cpu_share']:.3f} core (median of 1-s windows; most {rt['cpu_share_max']:.3f})")


if __name__ == "__main__":
    main()
