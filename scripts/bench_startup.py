#!/usr/bin/env python3
"""How long the rig's commands take to start, as a user or a healthcheck meets them.

Per command, over ``--runs`` runs: ``ait --help``; ``ait run monitor`` and ``ait run servo`` from
the spawn to their first HEARTBEAT on a private udpm URL (the registry imports only the service
asked for); ``ait rig config`` (every service imported and every parameter checked, what
``ait rig up`` does before it starts anything). Prints min / median / max in seconds.

Usage: python scripts/bench_startup.py [--runs 5]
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

AIT = str(Path(sys.executable).with_name("ait"))


def timed_exit(command: list[str]) -> float:
    started = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - started


def time_to_heartbeat(service: str, timeout_s: float = 60.0) -> float:
    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    lc = lcm.LCM(url)
    beats = []
    lc.subscribe("HEARTBEAT", lambda channel, data: beats.append(data))
    started = time.perf_counter()
    process = subprocess.Popen([AIT, "run", service], env={**os.environ, "LCM_DEFAULT_URL": url},
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        while not beats and time.perf_counter() - started < timeout_s:
            if select.select([lc.fileno()], [], [], 0.01)[0]:
                lc.handle()
        return time.perf_counter() - started
    finally:
        process.terminate()
        process.wait(timeout=10)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    figures = {
        "ait --help": lambda: timed_exit([AIT, "--help"]),
        "ait run monitor, to its first heartbeat": lambda: time_to_heartbeat("monitor"),
        "ait run servo, to its first heartbeat": lambda: time_to_heartbeat("servo"),
        "ait rig config (the default rig, checked)": lambda: timed_exit([AIT, "rig", "config", "--out", os.devnull]),
    }
    for label, measure in figures.items():
        seconds = np.array([measure() for _ in range(args.runs)])
        print(f"{label}: min {seconds.min():.2f} s, median {np.median(seconds):.2f} s, max {seconds.max():.2f} s")


if __name__ == "__main__":
    main()
