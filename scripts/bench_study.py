#!/usr/bin/env python3
"""Wall time of one 2-minute ARAT trial in lockstep, with the ground-truth stand-in (sim_objects) and
with the vision pipeline (camera + perception), and where the time goes, per service.

The rig is composed as ``ait study`` composes it (:func:`ait.study.runner.compose`) with the study's
recorder on the bus. The experimenter is the ``trials`` service when it is registered; otherwise a
stand-in that only instructs the transport (the trial then runs the full two minutes, the worst
case). Per service: its handlers (decode, validation, handler) and its periodic tasks; "bus and
recorder" is the rest.

The trial runs until the experimenter ends it (at the latest the 2-minute limit); the ratio of
virtual to wall time is the figure to compare with real time.

Usage: python scripts/bench_study.py [--seconds 120] [--modes ait,dc] [--object cube_50mm] [--skip-vision]
"""

import argparse
import tempfile
import time
from collections import defaultdict
from dataclasses import dataclass, replace
from itertools import product
from pathlib import Path

from ait import msgs
from ait.runtime import Lockstep, Periodic, Service, param
from ait.services import REGISTRY
from ait.study.recorder import CHANNEL_REGEX, Recorder
from ait.study.runner import StudyConfig, compose, decoder_file, trials_service

DESTINATION_M = (0.5, -0.5, 0.25)  # above the ARAT platform


@dataclass(frozen=True)
class InstructParams:
    object: str = param("cube_50mm", "the object to carry")


class Instruct(Service):
    """Bench-only stand-in when no trials service exists: one TRANSPORT instruction, no scoring."""

    name = "bench_instruct"
    Params = InstructParams
    outputs = ("TASK",)
    periodic = (Periodic("tick", hz=1.0),)

    def start(self, now: int) -> None:
        self.sent = False

    def tick(self, now: int, dt: float) -> None:
        if not self.sent:
            task = msgs.task_t()
            task.utime, task.action, task.object = now, msgs.task_t.ACTION_TRANSPORT, self.params.object
            task.destination = list(DESTINATION_M)
            self.ctx.publish("TASK", task)
            self.sent = True


def instruct(protocol, obj, mode, trials, time_limit_s):
    return Instruct, InstructParams(object=obj)


def timed(spent: dict, key: str, fn):
    def run(*args):
        started = time.perf_counter()
        try:
            return fn(*args)
        finally:
            spent[key] += time.perf_counter() - started
    return run


def one_trial(config: StudyConfig, obj: str, mode: str, seconds: float,
              decoder_path: Path) -> tuple[float, float, float, dict]:
    """(set-up s, run s, virtual s, per-service s) of one trial, ``seconds`` virtual at most."""
    spent: dict[str, float] = defaultdict(float)
    experimenter = trials_service if "trials" in REGISTRY else instruct
    started = time.perf_counter()
    recorder = Recorder()
    with Lockstep(seed=config.seed) as sim:
        sim.tap(CHANNEL_REGEX, timed(spent, "(study recorder)", recorder.on_message))
        compose(sim, config, obj, mode, decoder_path, experimenter)
        for host in sim.hosts:  # before start(), which queues the timers
            host.deliver = timed(spent, host.name, host.deliver)
            host.timers[:] = [replace(timer, fire=timed(spent, host.name, timer.fire)) for timer in host.timers]
        sim.start()
        set_up_s = time.perf_counter() - started
        spent.clear()
        started, begin = time.perf_counter(), sim.now
        sim.run_for(seconds, stop_when=lambda: recorder.ended >= 1)
        run_s = time.perf_counter() - started
        virtual_s = (sim.now - begin) / 1e6
    spent["(bus and lockstep)"] = run_s - sum(spent.values())
    return set_up_s, run_s, virtual_s, dict(spent)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=120.0, help="virtual s of the trial (default 120)")
    parser.add_argument("--modes", default="ait,dc")
    parser.add_argument("--object", default="cube_50mm")
    parser.add_argument("--skip-vision", action="store_true")
    args = parser.parse_args()
    print(f"experimenter: {'trials service' if 'trials' in REGISTRY else 'instruction-only stand-in'}")
    with tempfile.TemporaryDirectory() as folder:
        for vision, mode in product((False,) if args.skip_vision else (False, True), args.modes.split(",")):
            config = StudyConfig("arat", 1, (mode,), 1, 0, (args.object,), vision, args.seconds)
            decoder_path = decoder_file(config.profile, config.seed, Path(folder))
            set_up_s, run_s, virtual_s, spent = one_trial(config, args.object, mode, args.seconds, decoder_path)
            label = "vision (camera + perception)" if vision else "ground truth (sim_objects)"
            print(f"\n{label}, {mode}: {virtual_s:.1f} s virtual in {run_s:.1f} s wall "
                  f"({virtual_s / run_s:.2f}x real time), set-up {set_up_s:.1f} s")
            for name, seconds in sorted(spent.items(), key=lambda item: -item[1]):
                print(f"  {name:24s} {seconds:7.2f} s  {100 * seconds / run_s:5.1f} %")


if __name__ == "__main__":
    main()
