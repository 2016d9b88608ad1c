#!/usr/bin/env python3
"""Measures the emulator on this machine and prints the figures.

1. Lockstep, full ARAT scene (table, platform, 5 cm cube), arm idle: wall time per 500 Hz step
   (physics, hand drives, WAM_STATE and WAM_FT out, HAND_STATE and SIM_TRUTH at 50 Hz), p50/p99,
   and the real-time factor.
2. Real time: `ait run emulator` as its own process for --seconds: WAM_STATE rate as a listener
   counts it, and the step task's lateness from the emulator's heartbeats.

Usage: python scripts/bench_emulator.py [--seconds 60]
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

from ait import msgs
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose

AIT = str(Path(sys.executable).with_name("ait"))
ARAT = {"emulator": {"scene": "arat_cube_50mm", "start_pose": "neutral"}}


def lockstep_steps(steps: int = 5000) -> tuple[np.ndarray, float]:
    rig = RigConfig(services=("emulator",), objects_from="none")
    with compose(rig.updated(ARAT, source="bench_emulator")) as sim:
        sim.run_for(0.1)
        durations = []
        started = time.perf_counter()
        for _ in range(steps):
            t = time.perf_counter()
            sim.run_for(0.002)
            durations.append(time.perf_counter() - t)
        wall = time.perf_counter() - started
    return np.array(durations) * 1e3, steps * 0.002 / wall


def realtime(seconds: float) -> dict:
    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    emulator = subprocess.Popen([AIT, "run", "emulator", "--set", "scene=arat_cube_50mm",
                                 "--set", "start_pose=neutral"], env={**os.environ, "LCM_DEFAULT_URL": url},
                                stderr=subprocess.DEVNULL)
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
        emulator.terminate()
        emulator.wait()
    windows = [b.tasks[0] for b in beats if b.name == "emulator" and b.tasks and b.uptime_s > 3]
    return {
        "rate_hz": (len(states) - 1) / (states[-1] - states[0]),
        "lateness_p50_us": np.median([w.lateness_p50_s for w in windows]) * 1e6,
        "lateness_p99_us": np.median([w.lateness_p99_s for w in windows]) * 1e6,
        "lateness_p99_worst_us": max(w.lateness_p99_s for w in windows) * 1e6,
        "duration_p99_us": np.median([w.duration_p99_s for w in windows]) * 1e6,
        "overruns": windows[-1].overruns - windows[0].overruns,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="length of the real-time run")
    args = parser.parse_args()
    durations, factor = lockstep_steps()
    p50, p99 = np.percentile(durations, [50, 99])
    print("lockstep, ARAT scene, 5000 steps of 2 ms")
    print(f"  wall per step  p50 {p50:.3f} ms   p99 {p99:.3f} ms   real-time factor {factor:.1f}x")
    rt = realtime(args.seconds)
    print(f"real time, {args.seconds:g} s")
    print(f"  WAM_STATE {rt['rate_hz']:.1f} Hz   step lateness p50 {rt['lateness_p50_us']:.0f} us   "
          f"p99 {rt['lateness_p99_us']:.0f} us (worst 1-s window {rt['lateness_p99_worst_us']:.0f} us)   "
          f"step compute p99 {rt['duration_p99_us']:.0f} us   overruns {rt['overruns']}")


if __name__ == "__main__":
    main()
