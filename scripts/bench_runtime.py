#!/usr/bin/env python3
"""Measures the runtime's figures on this machine and prints them.

1. Round trip between two processes over udpm ttl=0, 5,000 trips each: raw LCM (bytes echoed by a
   bare LCM loop), raw LCM with typed messages (the same loop decoding the command and encoding an
   answer, as hand-written LCM code does), and the runtime (two services under `ait run`, which also
   validate every message they receive and publish).
2. A 500 Hz periodic task in real time for 30 s: lateness and overruns, idle and with another
   process keeping one core busy.
3. Lockstep speed: virtual seconds per wall second for an empty 500 Hz + 33 Hz schedule.

Usage: python scripts/bench_runtime.py [--seconds 30]
"""

import argparse
import os
import random
import select
import subprocess
import sys
import time
from pathlib import Path

import lcm
import numpy as np

from ait import msgs
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose

SCRIPTS = Path(__file__).resolve().parent
REPO = SCRIPTS.parent
sys.path.insert(0, str(SCRIPTS))

from bench_services import TRIPS  # noqa: E402

AIT = str(Path(sys.executable).with_name("ait"))
RAW_ECHO = """
import lcm, sys
lc = lcm.LCM(sys.argv[1])
lc.subscribe("USER_COMMAND", lambda channel, data: lc.publish("SERVO_TARGET", data))
while True:
    lc.handle()
"""
TYPED_ECHO = """
import lcm, sys
from ait import msgs

def answer(channel, data):
    command = msgs.user_command_t.decode(data)
    target = msgs.servo_target_t()
    target.cause_utime = command.utime
    lc.publish("SERVO_TARGET", target.encode())

lc = lcm.LCM(sys.argv[1])
lc.subscribe("USER_COMMAND", answer)
while True:
    lc.handle()
"""


def private_url() -> str:
    return f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"


def percentiles_us(samples) -> str:
    p50, p99 = np.percentile(samples, [50, 99])
    return f"p50 {p50:7.1f} us   p99 {p99:7.1f} us   max {max(samples):8.1f} us"


def raw_round_trips(echo_code: str, typed: bool) -> list[float]:
    url = private_url()
    echo = subprocess.Popen([sys.executable, "-c", echo_code, url])
    lc = lcm.LCM(url)
    answers = []

    def on_answer(channel, data):
        if typed:
            msgs.servo_target_t.decode(data)
        answers.append(time.perf_counter())

    lc.subscribe("SERVO_TARGET", on_answer)
    command = msgs.user_command_t()
    command.source = "bench"
    samples = []
    try:
        while len(samples) < TRIPS:
            answers.clear()
            sent = time.perf_counter()
            command.utime = len(samples) + 1
            lc.publish("USER_COMMAND", command.encode())
            ready, _, _ = select.select([lc.fileno()], [], [], 0.1)
            if ready:
                lc.handle()
            if answers:
                samples.append((answers[0] - sent) * 1e6)
    finally:
        echo.kill()
    return samples


def start(service: str, url: str) -> subprocess.Popen:
    """``service`` is a ``module:Class`` under scripts/ or the repo (the tests' fixtures)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join((str(SCRIPTS), str(REPO))), "LCM_DEFAULT_URL": url}
    return subprocess.Popen([AIT, "run", service], env=env, stderr=subprocess.DEVNULL)


def heartbeats_of(url: str, name: str, until, timeout_s: float) -> list[msgs.heartbeat_t]:
    """Heartbeats of one service until ``until(beats)`` holds."""
    lc = lcm.LCM(url)
    beats = []

    def on_heartbeat(channel, data):
        beat = msgs.heartbeat_t.decode(data)
        if beat.name == name:
            beats.append(beat)

    lc.subscribe("HEARTBEAT", on_heartbeat)
    deadline = time.monotonic() + timeout_s
    while not until(beats):
        if time.monotonic() > deadline:
            raise TimeoutError(f"{name} did not finish within {timeout_s} s")
        lc.handle_timeout(200)
    return beats


def runtime_round_trips() -> dict[str, float]:
    url = private_url()
    processes = [start("tests.fixtures.services:Ponger", url), start("bench_services:RoundTrips", url)]
    try:
        beats = heartbeats_of(url, "bench_round_trips",
                              lambda b: b and "trips" in b[-1].metric_names, timeout_s=120)
    finally:
        for p in processes:
            p.terminate()
            p.wait()
    return dict(zip(beats[-1].metric_names, beats[-1].metric_values))


def lateness(seconds: float, load: bool) -> str:
    url = private_url()
    burner = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if load else None
    tick = start("bench_services:Tick", url)
    try:
        beats = heartbeats_of(url, "bench_tick", lambda b: len(b) >= seconds + 2, timeout_s=seconds + 30)
    finally:
        tick.terminate()
        tick.wait()
        if burner:
            burner.kill()
    windows = [b.tasks[0] for b in beats[2:]]  # skip start-up: the first windows include imports
    p50 = np.median([w.lateness_p50_s for w in windows]) * 1e6
    p99_median = np.median([w.lateness_p99_s for w in windows]) * 1e6
    p99_worst = max(w.lateness_p99_s for w in windows) * 1e6
    worst = max(w.lateness_max_s for w in windows) * 1e6
    rate = np.mean([w.achieved_hz for w in windows])
    overruns = windows[-1].overruns - beats[1].tasks[0].overruns
    return (f"{rate:7.2f} Hz   lateness p50 {p50:6.1f} us   p99 {p99_median:6.1f} us (worst 1-s window "
            f"{p99_worst:6.1f} us)   max {worst:7.1f} us   overruns {overruns}")


def lockstep_speed(virtual_s: float) -> float:
    with compose(RigConfig(services=("bench_services:EmptySchedule",), objects_from="none")) as sim:
        started = time.perf_counter()
        sim.run_for(virtual_s)
        return virtual_s / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0, help="length of each real-time run")
    args = parser.parse_args()
    print(f"round trip over udpm ttl=0, {TRIPS} trips")
    print(f"  raw LCM       {percentiles_us(raw_round_trips(RAW_ECHO, typed=False))}")
    print(f"  typed LCM     {percentiles_us(raw_round_trips(TYPED_ECHO, typed=True))}")
    rt = runtime_round_trips()
    print(f"  runtime       p50 {rt['p50_us']:7.1f} us   p99 {rt['p99_us']:7.1f} us   max {rt['max_us']:8.1f} us")
    print(f"500 Hz task in real time, {args.seconds:g} s")
    print(f"  idle          {lateness(args.seconds, load=False)}")
    print(f"  one core busy {lateness(args.seconds, load=True)}")
    print("lockstep, empty 500 Hz + 33 Hz schedule")
    print(f"  {lockstep_speed(60.0):.0f} virtual s per wall s")


if __name__ == "__main__":
    main()
