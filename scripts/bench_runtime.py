#!/usr/bin/env python3
"""Measures the runtime's figures on this machine and prints them.

1. Round trip between two processes over udpm ttl=0: raw LCM (bytes echoed by a bare LCM loop), raw
   LCM with typed messages (the same loop decoding the command and encoding an answer, as
   hand-written LCM code does), and the runtime (two services under `ait run`, which also validate
   every message they receive and publish). The three take turns, a round of TRIPS trips each, so
   that what else the machine does slows them alike; the ratio of runtime to raw is given per round
   and as the median of the rounds'. Each runs on a bus of its own with only its two ends listening.
2. A 500 Hz periodic task in real time for 30 s: lateness and overruns, idle and with another
   process keeping one core busy.
3. Lockstep speed: virtual seconds per wall second for an empty 500 Hz + 33 Hz schedule.

Usage: python scripts/bench_runtime.py [--rounds 9] [--seconds 30] [--round-trips-only]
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

from bench_services import RESULT, TRIPS  # noqa: E402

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


class RawPinger:
    """The benchmark's end of a raw LCM round trip: an echo process on a bus of its own, pinged."""

    def __init__(self, echo_code: str, typed: bool):
        url = private_url()
        self.echo = subprocess.Popen([sys.executable, "-c", echo_code, url])
        self.lc = lcm.LCM(url)
        self.typed = typed
        self.answers: list[float] = []
        self.lc.subscribe("SERVO_TARGET", self._on_answer)
        self.round(100)  # the echo up and warm

    def _on_answer(self, channel, data):
        if self.typed:
            msgs.servo_target_t.decode(data)
        self.answers.append(time.perf_counter())

    def round(self, trips: int = TRIPS) -> list[float]:
        """Round trips in us, each from before the command's encoding to its answer's arrival."""
        command = msgs.user_command_t()
        command.source = "bench"
        samples = []
        while len(samples) < trips:
            self.answers.clear()
            sent = time.perf_counter()
            command.utime = len(samples) + 1
            self.lc.publish("USER_COMMAND", command.encode())
            ready, _, _ = select.select([self.lc.fileno()], [], [], 0.1)
            if ready:
                self.lc.handle()
            if self.answers:
                samples.append((self.answers[0] - sent) * 1e6)
        return samples

    def close(self) -> None:
        self.echo.kill()


def start(service: str, url: str, stderr=subprocess.DEVNULL) -> subprocess.Popen:
    """``service`` is a ``module:Class`` under scripts/ or the repo (the tests' fixtures)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join((str(SCRIPTS), str(REPO))), "LCM_DEFAULT_URL": url}
    return subprocess.Popen([AIT, "run", service], env=env, stderr=stderr, text=True)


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


def runtime_round(url: str, timeout_s: float = 60.0) -> tuple[float, float]:
    """(p50, p99) in us of TRIPS round trips from a fresh ``RoundTrips`` to the ``Ponger`` on ``url``,
    read from its log: a heartbeat listener would be a third process on the bus."""
    trips = start("bench_services:RoundTrips", url, stderr=subprocess.PIPE)
    deadline = time.monotonic() + timeout_s
    try:
        while select.select([trips.stderr], [], [], max(0.0, deadline - time.monotonic()))[0]:
            line = trips.stderr.readline()
            if not line:
                break
            if RESULT in line:
                words = line.split(RESULT)[1].split()
                figures = dict(zip(words[::2], map(float, words[1::2])))
                return figures["p50"], figures["p99"]
        raise RuntimeError(f"RoundTrips gave no figures within {timeout_s} s")
    finally:
        trips.terminate()
        trips.wait()


def round_trips(rounds: int) -> None:
    """Prints each round's p50 / p99 of raw LCM, typed LCM and the runtime and the runtime's ratio to
    raw, then the median of each column (the ratio's: of the rounds', each of figures taken together)."""
    url = private_url()
    ponger = start("tests.fixtures.services:Ponger", url)
    raw, typed = RawPinger(RAW_ECHO, typed=False), RawPinger(TYPED_ECHO, typed=True)
    try:
        heartbeats_of(url, "ponger", lambda beats: beats, timeout_s=60)
        print(f"round trip over udpm ttl=0: {rounds} rounds of {TRIPS} trips of each kind in turn, p50 / p99 us")
        print("  round     raw LCM          typed LCM        runtime          runtime / raw")
        rows = []
        for i in range(rounds):
            raw_p50, raw_p99 = np.percentile(raw.round(), [50, 99])
            typed_p50, typed_p99 = np.percentile(typed.round(), [50, 99])
            runtime_p50, runtime_p99 = runtime_round(url)
            rows.append((raw_p50, raw_p99, typed_p50, typed_p99, runtime_p50, runtime_p99,
                         runtime_p50 / raw_p50, runtime_p99 / raw_p99))
            print(f"  {i + 1:<6}  {_row(rows[-1])}")
        print(f"  median  {_row(np.median(rows, axis=0))}")
    finally:
        raw.close()
        typed.close()
        ponger.terminate()
        ponger.wait()


def _row(row) -> str:
    return "  ".join(f"{row[i]:6.1f} / {row[i + 1]:6.1f}" for i in (0, 2, 4)) + f"  {row[6]:4.2f} / {row[7]:4.2f}"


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
    parser.add_argument("--rounds", type=int, default=9, help="rounds of round trips of each kind")
    parser.add_argument("--seconds", type=float, default=30.0, help="length of each real-time run")
    parser.add_argument("--round-trips-only", action="store_true", help="skip the 500 Hz task and lockstep")
    args = parser.parse_args()
    round_trips(args.rounds)
    if args.round_trips_only:
        return
    print(f"500 Hz task in real time, {args.seconds:g} s")
    print(f"  idle          {lateness(args.seconds, load=False)}")
    print(f"  one core busy {lateness(args.seconds, load=True)}")
    print("lockstep, empty 500 Hz + 33 Hz schedule")
    print(f"  {lockstep_speed(60.0):.0f} virtual s per wall s")


if __name__ == "__main__":
    main()
