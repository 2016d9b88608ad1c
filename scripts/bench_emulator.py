#!/usr/bin/env python3
"""Measures the emulator on this machine and prints the figures.

1. Lockstep, full ARAT scene (table, platform, 5 cm cube): wall and CPU time of the 500 Hz step
   task (physics, hand drives, WAM_STATE and WAM_FT built, validated, encoded and published),
   p50/p99, PyBullet's stepSimulation's share of it, and the real-time factor. The HAND_STATE and
   SIM_TRUTH tasks (50 Hz) are timed apart.
2. Real time: the emulator as its own process (`ait run`, timed as in 1.) for --seconds, on a
   private LCM URL: WAM_STATE rate as a listener counts it, and from the emulator's heartbeats the
   step's wall and CPU time, publishing on the bus included, its lateness, and the process's CPU
   time (`cpu_share`, 1.0 = one core).
3. The codecs of the 500 Hz types (and HAND_STATE): us per encode and per decode, lcm-gen's
   generated code against the runtime's compiled one.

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
import timeit
from functools import partial
from pathlib import Path

import lcm
import numpy as np
import pybullet

from ait import msgs
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from ait.runtime.codecs import codec
from services import load

AIT = str(Path(sys.executable).with_name("ait"))
SCENE, START_POSE = "arat_cube_50mm", "neutral"


TIMINGS = {"step": [], "step_cpu": [], "physics": [], "publish_hand": [], "publish_truth": []}  # s
_physics_s = [0.0]  # stepSimulation's share of the task being timed
WINDOW_STEPS = 500  # the step's figures in the heartbeat are over the last second


class TimedEmulator(load("emulator")):
    """The emulator with each task timed, the step's CPU time too (its thread's: not LCM's receive
    thread), and stepSimulation's part of the step; in real time its heartbeat carries the step's
    figures over the last second."""

    def _timed(self, name: str, task, now: int, dt: float) -> None:
        _physics_s[0] = 0.0
        started, cpu_started = time.perf_counter(), time.thread_time()
        task(now, dt)
        TIMINGS[name].append(time.perf_counter() - started)
        if name == "step":
            TIMINGS["step_cpu"].append(time.thread_time() - cpu_started)
            TIMINGS["physics"].append(_physics_s[0])

    def step(self, now, dt):
        self._timed("step", super().step, now, dt)
        if len(TIMINGS["step"]) % WINDOW_STEPS == 0:
            for name in ("step", "step_cpu"):
                p50, p99 = np.percentile(TIMINGS[name][-WINDOW_STEPS:], [50, 99]) * 1e3
                self.ctx.metrics.update({f"{name}_p50_ms": p50, f"{name}_p99_ms": p99})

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
    timed = {**env, "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")])}
    processes = [subprocess.Popen([AIT, "run", f"{Path(__file__).stem}:TimedEmulator", "--set", f"scene={SCENE}",
                                   "--set", f"start_pose={START_POSE}"], env=timed, stderr=subprocess.DEVNULL)]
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
    metrics = [dict(zip(b.metric_names, b.metric_values)) for b in emulator]
    cpu = [m["cpu_share"] for m in metrics]
    return {
        **{name: float(np.median([m[name] for m in metrics if name in m]))
           for name in ("step_p50_ms", "step_p99_ms", "step_cpu_p50_ms", "step_cpu_p99_ms")},
        "rate_hz": (len(states) - 1) / (states[-1] - states[0]),
        "lateness_p50_us": np.median([w.lateness_p50_s for w in windows]) * 1e6,
        "lateness_p99_us": np.median([w.lateness_p99_s for w in windows]) * 1e6,
        "lateness_p99_worst_us": max(w.lateness_p99_s for w in windows) * 1e6,
        "cpu_share": float(np.median(cpu)),
        "cpu_share_max": max(cpu),
        "overruns": windows[-1].overruns - windows[0].overruns,
    }


def codec_costs(count: int = 20000) -> dict[str, list[float]]:
    """us per encode and per decode of each type: [generated encode, compiled encode, generated decode,
    compiled decode], the best of seven runs of ``count``."""
    out = {}
    for msg_type in (msgs.wam_state_t, msgs.wam_command_t, msgs.wam_ft_t, msgs.hand_state_t):
        msg, fast = msg_type(), codec(msg_type)
        data = msg.encode()
        calls = (msg.encode, partial(fast.encode, msg), partial(msg_type.decode, data), partial(fast.decode, data))
        out[msg_type.__name__] = [min(timeit.repeat(call, number=count, repeat=7)) / count * 1e6 for call in calls]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="length of the real-time run")
    parser.add_argument("--servo", action="store_true", help="the servo beside it, holding the arm")
    args = parser.parse_args()
    arm = "held by the servo" if args.servo else "idle"
    print("codecs, us per message: lcm-gen's generated code -> the runtime's compiled one")
    for name, (encode, fast_encode, decode, fast_decode) in codec_costs().items():
        print(f"  {name:14s} encode {encode:.2f} -> {fast_encode:.2f}   decode {decode:.2f} -> {fast_decode:.2f}")
    ls = lockstep_steps(servo=args.servo)
    (p50, p99), (cpu_p50, cpu_p99) = np.percentile(ls["step"], [50, 99]), np.percentile(ls["step_cpu"], [50, 99])
    print(f"lockstep, ARAT scene, arm {arm}, 5000 steps of 2 ms")
    print(f"  step, publishing included: wall p50 {p50:.3f} ms p99 {p99:.3f} ms, CPU p50 {cpu_p50:.3f} ms "
          f"p99 {cpu_p99:.3f} ms   (stepSimulation p50 {np.median(ls['physics']):.3f} ms)"
          f"   real-time factor {ls['real_time_factor']:.1f}x")
    print(f"  50 Hz tasks p50: HAND_STATE {np.median(ls['publish_hand']):.3f} ms   "
          f"SIM_TRUTH {np.median(ls['publish_truth']):.3f} ms")
    rt = realtime(args.seconds, servo=args.servo)
    print(f"real time, arm {arm}, {args.seconds:g} s")
    print(f"  WAM_STATE {rt['rate_hz']:.1f} Hz   overruns {rt['overruns']}")
    print(f"  step, publishing on the bus included: wall p50 {rt['step_p50_ms']:.3f} ms "
          f"p99 {rt['step_p99_ms']:.3f} ms, CPU p50 {rt['step_cpu_p50_ms']:.3f} ms p99 {rt['step_cpu_p99_ms']:.3f} ms "
          f"(medians of 1-s windows)")
    print(f"  step lateness p50 {rt['lateness_p50_us']:.0f} us   p99 {rt['lateness_p99_us']:.0f} us "
          f"(worst 1-s window {rt['lateness_p99_worst_us']:.0f} us)")
    print(f"  emulator process CPU {rt['cpu_share']:.3f} core (median of 1-s windows; most {rt['cpu_share_max']:.3f})")


if __name__ == "__main__":
    main()
