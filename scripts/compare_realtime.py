#!/usr/bin/env python3
"""Runs the same study in lockstep and in real time, and prints them side by side.

The same blocks, seeds and decoder both ways: lockstep as ``ait study`` runs it (one process, a
virtual clock), real time as ``ait study --realtime --start-rig`` does (each block's rig started by
``ait rig up``, every service a process on the wall clock). Prints every trial's outcome, time and
effort (path length, sub-movements) from both, the success count per mode and way, and writes both
studies and a picture per object of their hand paths, side by side, to --out.

Usage: python scripts/compare_realtime.py [--seed 0] [--trials 2] [--modes ait,dc] [--objects ...] [--vision]
                                          [--time-limit-s T]
"""

import argparse
import dataclasses
import json
from pathlib import Path

from ait.launcher.cli import default_compose_file
from ait.study.files import write_study
from ait.study.plots import plot_side_by_side
from ait.study.progress import Progress
from ait.study.realtime import run_started_study
from ait.study.runner import StudyConfig, decoder_file, run_study, study_rig

WAYS = ("lockstep", "real time")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--protocol", default="arat")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--trials", type=int, default=2, help="per object and mode")
    parser.add_argument("--modes", default="ait,dc")
    parser.add_argument("--objects", default="", help="comma-separated (default: the protocol's)")
    parser.add_argument("--vision", action="store_true", help="camera + perception, as the default rig")
    parser.add_argument("--time-limit-s", type=float, help="per trial (default: the trials service's)")
    parser.add_argument("--out", type=Path, help="default results/compare-PROTOCOL-seedS")
    args = parser.parse_args()
    rig = study_rig()
    if args.vision:
        rig = rig.updated({"objects_from": "vision"}, "--vision")
    config = StudyConfig(args.protocol, 1, tuple(args.modes.split(",")), args.trials, args.seed,
                         tuple(o for o in args.objects.split(",") if o), args.time_limit_s,
                         rig=dataclasses.replace(rig, seed=args.seed))
    out = args.out or Path("results") / f"compare-{args.protocol}-seed{args.seed}"
    decoder = decoder_file(config.profile, config.seed, out)
    total = config.trials * len(config.modes) * len(config.object_names)
    progress = Progress(total)
    lockstep = run_study(config, out, on_progress=progress.update, decoder_path=decoder)
    progress.close()
    progress = Progress(total)
    out.mkdir(parents=True, exist_ok=True)
    realtime = run_started_study(config, decoder, default_compose_file(), out / "rigs.out", progress.update)
    progress.close()
    title = f"{args.protocol}, subject 1, seed {args.seed}, {'vision' if args.vision else 'ground-truth objects'}"
    for way, result in zip(WAYS, (lockstep, realtime)):
        write_study(result, out / way.replace(" ", "_"), f"{title}, {way}", config.rig)
    print(side_by_side(lockstep.records, realtime.records), end="")
    for obj in config.object_names:
        runs = {way: [(r, t) for r, t in zip(result.records, result.trials) if r["object"] == obj]
                for way, result in zip(WAYS, (lockstep, realtime))}
        plot_side_by_side(runs, out / f"paths_{obj}.png", f"{title}: {obj}")
    (out / "config.json").write_text(json.dumps(vars(args), default=str, indent=1))
    print(f"both studies (lockstep/, real_time/, each with its rig.yaml) and the paths side by side "
          f"(paths_OBJECT.png) in {out}")


def side_by_side(lockstep: list[dict], realtime: list[dict]) -> str:
    """A row per trial with both ways' outcome, time and effort; then successes per mode."""
    def key(record):
        return record["mode"], record["object"], record["trial"]

    timed = {key(r): r for r in realtime}
    lines = ["| mode | object | trial | lockstep | real time |", "|---|---|---|---|---|"]
    for record in lockstep:
        other = timed.get(key(record))
        lines.append(f"| {record['mode']} | {record['object']} | {record['trial'] + 1} | {_cell(record)} | "
                     f"{_cell(other) if other else 'not run'} |")
    lines.append("")
    for mode in dict.fromkeys(r["mode"] for r in lockstep):
        counts = [sum(r["mode"] == mode and r["success"] for r in records) for records in (lockstep, realtime)]
        runs = [sum(r["mode"] == mode for r in records) for records in (lockstep, realtime)]
        lines.append(f"{mode}: lockstep {counts[0]}/{runs[0]} succeeded, real time {counts[1]}/{runs[1]} "
                     f"(difference {counts[1] - counts[0]:+d})")
    return "\n".join(lines) + "\n"


def _cell(record: dict) -> str:
    return (f"{record['outcome'].lower()} {record['duration_s']:.1f} s, "
            f"{record['path_length_m']:.2f} m / {record['submovements']} sub-mvts")


if __name__ == "__main__":
    main()
