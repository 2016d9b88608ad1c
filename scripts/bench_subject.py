#!/usr/bin/env python3
"""Measures the simulated subject on this machine and prints the figures.

1. Step time per bin, both profiles: the subject's bin task (delayed view, forward kinematics and
   Jacobian of the seen arm, phases, control law, noise, the population's threshold crossings,
   the NEURAL_BINS message) while it reaches toward a target with the arm in view; p50 / p99 / max.
2. NEURAL_BINS in lockstep: bins per virtual second, and how many virtual seconds one wall second runs.
3. In real time (--realtime S): ``ait run subject`` as its own process; the NEURAL_BINS rate and
   the inter-arrival gaps (p50 / p99 / max) as a listener sees them.

Usage: python scripts/bench_subject.py [--bins 3000] [--realtime 20]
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
from ait.bci.population import PROFILES
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose

NEUTRAL_RAD = load_description().arm.poses_rad["neutral"]


def arm_in_view(now: int, t_s: float) -> tuple[msgs.wam_state_t, msgs.hand_state_t]:
    """The arm swaying round the neutral pose, so the subject sees motion, and an open hand."""
    arm = msgs.wam_state_t()
    arm.utime = now
    arm.position = (NEUTRAL_RAD + 0.2 * np.sin(t_s) * np.array([1, 1, 0, -1, 0, 0, 0])).tolist()
    arm.velocity = (0.2 * np.cos(t_s) * np.array([1, 1, 0, -1, 0, 0, 0])).tolist()
    hand = msgs.hand_state_t()
    hand.utime = now
    return arm, hand


def subject_alone(profile_name: str) -> RigConfig:
    """The subject without the rig: what it sees of the arm is what this script publishes."""
    rig = RigConfig(services=("subject",), objects_from="none", seed=0)
    return rig.updated({"subject": {"profile": profile_name}}, source="bench_subject")


def step_times_ms(profile_name: str, n_bins: int) -> np.ndarray:
    with compose(subject_alone(profile_name)) as sim:
        subject = sim.service("subject")
        sim.start()
        task = msgs.task_t()
        task.action = msgs.task_t.ACTION_REACH
        task.destination = (grasp_pose(load_description(), NEUTRAL_RAD)[:3, 3] + [0.1, -0.1, 0.0]).tolist()
        sim.publish("TASK", task)
        times = np.empty(n_bins)
        for index in range(n_bins):
            sim.run_for(subject.bin_us / 1e6)  # also runs the subject's own bin task
            for msg, channel in zip(arm_in_view(sim.now, index * subject.bin_us / 1e6), ("WAM_STATE", "HAND_STATE")):
                sim.publish(channel, msg)
            started = time.perf_counter()
            subject.emit_bin(sim.now, subject.bin_us / 1e6)
            times[index] = time.perf_counter() - started
    return 1e3 * times


def lockstep_rate(profile_name: str, seconds: float) -> tuple[float, float]:
    with compose(subject_alone(profile_name)) as sim:
        bins = []
        sim.tap("NEURAL_BINS", lambda channel, data, now: bins.append(now))
        started = time.perf_counter()
        sim.run_for(seconds)
        wall_s = time.perf_counter() - started
    return len(bins) / seconds, seconds / wall_s


def realtime(profile_name: str, seconds: float) -> dict[str, float]:
    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    ait = str(Path(sys.executable).with_name("ait"))
    process = subprocess.Popen([ait, "run", "subject", "--set", f"profile={profile_name}"],
                               env={**os.environ, "LCM_DEFAULT_URL": url}, stderr=subprocess.DEVNULL)
    lc = lcm.LCM(url)
    arrivals = []
    lc.subscribe("NEURAL_BINS", lambda channel, data: arrivals.append(time.monotonic()))
    try:
        while len(arrivals) < 10:  # up and binning
            lc.handle_timeout(100)
        arrivals.clear()
        started = time.monotonic()
        while time.monotonic() - started < seconds:
            lc.handle_timeout(10)
    finally:
        process.terminate()
        process.wait()
    gaps_ms = np.diff(arrivals) * 1e3
    return {"rate_hz": (len(arrivals) - 1) / (arrivals[-1] - arrivals[0]), "gap_p50_ms": np.percentile(gaps_ms, 50),
            "gap_p99_ms": np.percentile(gaps_ms, 99), "gap_max_ms": gaps_ms.max()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bins", type=int, default=3000)
    parser.add_argument("--seconds", type=float, default=60.0, help="virtual seconds for the lockstep rate")
    parser.add_argument("--realtime", type=float, default=0.0, help="also run the subject in real time this long")
    args = parser.parse_args()
    for profile in PROFILES:
        times = step_times_ms(profile.name, args.bins)
        rate_hz, speed = lockstep_rate(profile.name, args.seconds)
        print(f"{profile.name} ({profile.n_channels} channels, {profile.bin_s * 1e3:g} ms bins): step per bin "
              f"p50 {np.percentile(times, 50):.3f} ms  p99 {np.percentile(times, 99):.3f} ms  max {times.max():.3f} ms "
              f"({args.bins} bins); lockstep NEURAL_BINS {rate_hz:.2f} Hz at {speed:.0f}x real time")
        if args.realtime:
            rt = realtime(profile.name, args.realtime)
            print(f"  real time, {args.realtime:g} s: NEURAL_BINS {rt['rate_hz']:.2f} Hz, gaps p50 "
                  f"{rt['gap_p50_ms']:.2f} ms  p99 {rt['gap_p99_ms']:.2f} ms  max {rt['gap_max_ms']:.2f} ms")


if __name__ == "__main__":
    main()
