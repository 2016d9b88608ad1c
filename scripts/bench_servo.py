#!/usr/bin/env python3
"""Measures the servo on this machine and prints the figures.

1. Compute time per 500 Hz step: the servo's WAM_STATE handler (kinematics, least squares,
   nullspace, limits, PI, gravity, publishing WAM_COMMAND), in lockstep beside the emulator while it
   follows a velocity that sweeps the hand around the workspace; p50 / p99 / max (target p99 < 0.5 ms).
   Then the same with the process idle for 1.5 ms before each step, as it is between real-time steps:
   on this machine, a wake-up finds the caches cold and the same step takes two to three times longer.
2. Latency in lockstep: from a SERVO_TARGET's publication to the first WAM_COMMAND that carries its
   cause_utime, in 500 Hz steps.
3. In real time (--realtime S): the emulator and the servo as their own processes, targets at 50 Hz
   from this script: WAM_COMMAND rate and inter-arrival jitter as a listener sees them, and the
   latency from a target's publication to the first WAM_COMMAND that carries it (p50 / p99), and
   the step compute time that the servo's process reports in its heartbeats.

Usage: python scripts/bench_servo.py [--seconds 10] [--realtime 60]
"""

import argparse
import math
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
from services import load

Servo = load("servo")
TARGET_PERIOD_S = 0.02
STEP_US = 2000
IDLE_S = 0.0015  # between real-time steps, the servo waits ~1.5 ms for the next WAM_STATE


def sweeping_target(t: float) -> msgs.servo_target_t:
    target = msgs.servo_target_t()
    target.translation_mode = msgs.servo_target_t.TARGET_VELOCITY
    target.rotation_mode = msgs.servo_target_t.TARGET_HOLD
    target.linear_velocity = (0.0, 0.1 * math.cos(t), 0.05 * math.sin(2 * t))
    target.orientation = (0.0, 0.0, 0.0, 1.0)
    target.compliance_profile = "free"
    return target


class TimedServo(Servo):
    """The servo, its control step timed, after an idle pause if ``pause_s``."""

    durations: list[float] = []
    pause_s = 0.0

    def on_wam_state(self, msg, now):
        if self.pause_s:
            time.sleep(self.pause_s)
        started = time.perf_counter()
        super().on_wam_state(msg, now)
        self.durations.append(time.perf_counter() - started)


def measure(seconds: float, pause_s: float = 0.0) -> tuple[np.ndarray, list[int]]:
    """Step durations (ms) and, for every target, the steps until a WAM_COMMAND carried it."""
    TimedServo.pause_s = pause_s
    durations, latencies, pending = TimedServo.durations, [], {}
    rig = RigConfig(services=("emulator", f"{__name__}:TimedServo"), objects_from="none", seed=1)
    with compose(rig.updated({"emulator": {"start_pose": "neutral"}}, source="bench_servo")) as sim:
        def on_command(channel, data, now):
            cause = msgs.wam_command_t.decode(data).cause_utime
            if cause in pending:
                latencies.append((now - pending.pop(cause)) // STEP_US)
        sim.tap("WAM_COMMAND", on_command)
        sim.start()
        sim.run_for(0.2)
        durations.clear()
        for i in range(round(seconds / TARGET_PERIOD_S)):
            target = sweeping_target(i * TARGET_PERIOD_S)
            target.utime = target.cause_utime = pending_key = sim.now + 1  # unique, never a command's
            pending[pending_key] = sim.now
            sim.publish("SERVO_TARGET", target)
            sim.run_for(TARGET_PERIOD_S)
    return np.array(durations) * 1e3, latencies


def measure_realtime(seconds: float) -> dict[str, float]:
    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    env = {**os.environ, "LCM_DEFAULT_URL": url}
    ait = str(Path(sys.executable).with_name("ait"))
    rig = [subprocess.Popen([ait, "run", name, *extra], env=env, stderr=subprocess.DEVNULL)
           for name, extra in (("emulator", ["--set", "start_pose=neutral"]), ("servo", []))]
    lc = lcm.LCM(url)
    arrivals, latencies, sent = [], [], {}

    def on_command(channel, data):
        arrivals.append(time.monotonic())
        cause = msgs.wam_command_t.decode(data).cause_utime
        if cause in sent:
            latencies.append(time.monotonic() - sent.pop(cause))
    lc.subscribe("WAM_COMMAND", on_command)
    steps_ms = []  # the servo's own (p50, p99) of its WAM_STATE handler, per heartbeat

    def on_heartbeat(channel, data):
        beat = msgs.heartbeat_t.decode(data)
        if beat.name == "servo" and "on_wam_state_ms_p99" in beat.metric_names:
            metrics = dict(zip(beat.metric_names, beat.metric_values))
            steps_ms.append((metrics["on_wam_state_ms_p50"], metrics["on_wam_state_ms_p99"]))
    lc.subscribe("HEARTBEAT", on_heartbeat)
    try:
        while len(arrivals) < 500:  # both up and talking
            lc.handle_timeout(100)
        arrivals.clear()
        steps_ms.clear()
        started = next_target = time.monotonic()
        while time.monotonic() - started < seconds:
            if time.monotonic() >= next_target:
                target = sweeping_target(next_target - started)
                target.utime = target.cause_utime = time.time_ns() // 1000
                sent[target.cause_utime] = time.monotonic()
                lc.publish("SERVO_TARGET", target.encode())
                next_target += TARGET_PERIOD_S
            lc.handle_timeout(1)
    finally:
        for process in rig:
            process.terminate()
            process.wait()
    gaps_ms = np.diff(arrivals) * 1e3
    latency_ms = np.array(latencies) * 1e3
    return {"rate_hz": (len(arrivals) - 1) / (arrivals[-1] - arrivals[0]),
            "gap_p99_ms": np.percentile(gaps_ms, 99), "gap_max_ms": gaps_ms.max(),
            "latency_p50_ms": np.percentile(latency_ms, 50), "latency_p99_ms": np.percentile(latency_ms, 99),
            "targets": len(latency_ms), "step_ms": np.array(steps_ms[1:])}  # the first covers the start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated seconds to measure over")
    parser.add_argument("--realtime", type=float, default=0.0, help="also run the real-time rig for this long")
    args = parser.parse_args()
    durations, latencies = measure(args.seconds)
    p50, p99 = np.percentile(durations, [50, 99])
    print(f"servo step compute time over {len(durations)} steps: p50 {p50:.3f} ms, p99 {p99:.3f} ms, "
          f"max {durations.max():.3f} ms (target p99 < 0.5 ms)")
    idle = measure(args.seconds, pause_s=IDLE_S)[0]
    print(f"the same, each step after {IDLE_S * 1e3:g} ms idle: p50 {np.percentile(idle, 50):.3f} ms, "
          f"p99 {np.percentile(idle, 99):.3f} ms, max {idle.max():.3f} ms")
    print(f"SERVO_TARGET to the first WAM_COMMAND using it, lockstep: {min(latencies)}..{max(latencies)} steps "
          f"of 2 ms over {len(latencies)} targets")
    if args.realtime:
        rt = measure_realtime(args.realtime)
        print(f"real time, {args.realtime:g} s: WAM_COMMAND {rt['rate_hz']:.1f} Hz, gaps p99 {rt['gap_p99_ms']:.2f} ms "
              f"max {rt['gap_max_ms']:.2f} ms; SERVO_TARGET to WAM_COMMAND p50 {rt['latency_p50_ms']:.2f} ms "
              f"p99 {rt['latency_p99_ms']:.2f} ms over {rt['targets']} targets")
        p50s, p99s = rt["step_ms"].T
        print(f"real time, the servo's own step compute time (its heartbeats, 1 s windows): "
              f"p50 {np.median(p50s):.3f} ms, p99 median {np.median(p99s):.3f} ms, "
              f"worst window {p99s.max():.3f} ms over {len(p99s)} windows")


if __name__ == "__main__":
    main()
