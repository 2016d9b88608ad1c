#!/usr/bin/env python3
"""Wall time of one 2-minute ARAT trial in lockstep, with the ground-truth stand-in (sim_objects) and
with the vision pipeline (camera + perception), and where the time goes, per service.

The rig is the block's as ``ait study`` runs it (:func:`ait.study.runner.block_rig`, composed by
:func:`ait.rig.lockstep.compose`) with the study's recorder on the bus and the ``trials`` service as
the experimenter. Per service: its handlers (decode, validation, handler) and its periodic tasks;
the study's recorder (its tap) apart; "bus and lockstep" is the rest.

The trial runs until the experimenter ends it (at the latest at its 2-minute limit); the ratio of
virtual to wall time is the figure to compare with real time, and a full 2-minute trial's wall time
is 120 s over it.

Usage: python scripts/bench_study.py [--seconds 120] [--modes ait,dc] [--object cube_50mm] [--skip-vision]
"""

import argparse
import tempfile
import time
from collections import defaultdict
from dataclasses import replace
from itertools import product
from pathlib import Path

from ait.rig.lockstep import compose
from ait.study.recorder import CHANNEL_REGEX, Recorder
from ait.study.runner import StudyConfig, block_rig, decoder_file, study_rig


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
    started = time.perf_counter()
    recorder = Recorder()
    with compose(block_rig(config, obj, mode, decoder_path)) as sim:
        sim.tap(CHANNEL_REGEX, timed(spent, "(study recorder)", recorder.on_message))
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
    with tempfile.TemporaryDirectory() as folder:
        for vision, mode in product((False,) if args.skip_vision else (False, True), args.modes.split(",")):
            rig = replace(study_rig(), objects_from="vision") if vision else study_rig()
            config = StudyConfig("arat", 1, (mode,), trials=1, seed=0, objects=(args.object,),
                                 time_limit_s=args.seconds, rig=rig)
            decoder_path = decoder_file(config.profile, config.seed, Path(folder))
            set_up_s, run_s, virtual_s, spent = one_trial(config, args.object, mode, args.seconds, decoder_path)
            label = "vision (camera + perception)" if vision else "ground truth (sim_objects)"
            print(f"\n{label}, {mode}: {virtual_s:.1f} s virtual in {run_s:.1f} s wall "
                  f"({virtual_s / run_s:.2f}x real time: a 2-minute trial in {120 * run_s / virtual_s:.0f} s), "
                  f"set-up {set_up_s:.1f} s")
            for name, seconds in sorted(spent.items(), key=lambda item: -item[1]):
                print(f"  {name:24s} {seconds:7.2f} s  {100 * seconds / run_s:5.1f} %")


if __name__ == "__main__":
    main()
