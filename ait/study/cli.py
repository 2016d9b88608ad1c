"""``ait study PROTOCOL``: the paper's experiments with a simulated subject, scored per trial.

Lockstep by default (the whole rig in this process, as fast as it computes); ``--realtime`` listens
to a running rig instead. Writes records.jsonl / records.csv, summary.md (the paper's table layout)
and trajectories_OBJECT.png to ``--out``, and prints the table.
"""

import dataclasses
import logging
import sys
from pathlib import Path

from ait.runtime.cli import add_rig_args
from ait.runtime.params import ParamError
from ait.study.progress import Progress
from ait.study.protocols import PROTOCOLS

MODES = ("ait", "dc")  # assist's; imported here, the rig would load with `ait --help`


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("study", help="run an experiment protocol (ARAT, Box and Blocks, multi-object) "
                                                 "with a simulated subject and score it")
    parser.add_argument("protocol", choices=PROTOCOLS)
    parser.add_argument("--subject", type=int, choices=(1, 2), default=1, help="profile subject_1 or subject_2")
    parser.add_argument("--modes", default="ait,dc", help="assist modes, in order (default ait,dc)")
    parser.add_argument("--trials", type=int, default=3, help="per object and mode (default 3, as the paper)")
    parser.add_argument("--seed", type=int, help="the session: subject's day, decoder calibration and every "
                                                 "block's randomness (default: the config's seed, else 0)")
    parser.add_argument("--objects", help="comma-separated scene instances (default: all of the protocol's)")
    parser.add_argument("--vision", action="store_true", help="camera + perception instead of the ground-truth "
                                                              "stand-in sim_objects")
    parser.add_argument("--realtime", action="store_true", help="listen to a running rig (ait rig up) over LCM; "
                                                                "one mode, the one assist runs in")
    parser.add_argument("--start-rig", action="store_true",
                        help="--realtime: start each block's own rig (ait rig up, on a bus of its own) instead of "
                             "listening to a running one; any modes")
    parser.add_argument("--no-start-trials", action="store_true",
                        help="--realtime: print the trials service's command instead of starting it")
    parser.add_argument("--url", help="--realtime: LCM URL (default: $LCM_DEFAULT_URL or the rig's)")
    parser.add_argument("--decoder", type=Path, help="decoder file to use (default: calibrated for the subject "
                                                     "and seed on first use, kept in --out)")
    parser.add_argument("--out", type=Path,
                        help="folder for the results (default results/PROTOCOL-sN-seedS, git-ignored)")
    parser.add_argument("--time-limit-s", type=float, help="per trial (default: the trials service's)")
    add_rig_args(parser)
    parser.set_defaults(func=study_command)


def study_command(args) -> int:
    from ait.study.files import write_study
    from ait.study.runner import run_study
    from ait.study.tables import summary_table

    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(message)s")
    modes = tuple(mode.strip() for mode in args.modes.split(",") if mode.strip())
    if unknown := [mode for mode in modes if mode not in MODES]:
        print(f"ait study: unknown mode {', '.join(unknown)}; modes: {', '.join(MODES)}", file=sys.stderr)
        return 2
    objects = tuple(name.strip() for name in (args.objects or "").split(",") if name.strip())
    if unknown := [obj for obj in objects if obj not in PROTOCOLS[args.protocol].objects]:
        print(f"ait study: {args.protocol} has no object {', '.join(unknown)}; its objects: "
              f"{', '.join(PROTOCOLS[args.protocol].objects)}", file=sys.stderr)
        return 2
    if args.start_rig and not args.realtime:
        print("ait study: --start-rig goes with --realtime", file=sys.stderr)
        return 2
    if args.realtime and not args.start_rig and len(modes) != 1:
        print("ait study --realtime: give one mode (--modes ait or dc), the one the rig's assist runs in, or start "
              "each block's rig (--start-rig)", file=sys.stderr)
        return 2
    try:
        config = _study_config(args, modes, objects)
    except ParamError as error:
        print(f"ait study: {error}", file=sys.stderr)
        return 2
    out = args.out or Path("results") / f"{args.protocol}-s{args.subject}-seed{config.seed}"
    progress = Progress(args.trials * len(modes) * len(config.object_names))
    try:
        if args.start_rig:
            from ait.launcher.cli import default_compose_file
            from ait.study.realtime import run_started_study
            from ait.study.runner import decoder_file

            out.mkdir(parents=True, exist_ok=True)
            decoder = args.decoder or decoder_file(config.profile, config.seed, out)
            result = run_started_study(config, decoder, default_compose_file(), out / "rigs.out", progress.update)
        elif args.realtime:
            result = _realtime(config, args, progress)
        else:
            result = run_study(config, out, on_progress=progress.update, decoder_path=args.decoder)
    except (RuntimeError, ParamError) as error:
        progress.close()
        print(f"ait study: {error}", file=sys.stderr)
        return 2
    progress.close()
    vision = config.rig.objects_from == "vision"
    title = (f"{args.protocol}, subject {args.subject}, seed {config.seed}, "
             f"{'vision' if vision else 'ground-truth objects'}{', real time' if args.realtime else ''}")
    paths = write_study(result, out, title, config.rig)
    print(summary_table(result.records), end="")
    print(f"results in {out}: {', '.join(path.name for path in paths)}")
    return 0


def _study_config(args, modes: tuple[str, ...], objects: tuple[str, ...]):
    """The study of the command line: its rig from --config and --set over the study's defaults, the
    seed from --seed, else the config's."""
    from ait.rig.config import RigConfig
    from ait.study.runner import StudyConfig, study_rig

    rig = RigConfig.load(args.config, args.overrides, study_rig())
    if args.vision:
        rig = rig.updated({"objects_from": "vision"}, "--vision")
    seed = rig.seed if args.seed is None else args.seed
    return StudyConfig(args.protocol, args.subject, modes, args.trials, seed, objects, args.time_limit_s,
                       dataclasses.replace(rig, seed=seed))


def _realtime(config, args, progress: Progress):
    from ait.study.realtime import run_realtime_block
    from ait.study.runner import StudyResult

    result = StudyResult()
    for obj in config.object_names:
        before = len(result.records)
        def report(ended: int, wall_s: float, obj=obj, before=before) -> None:
            progress.update(before + ended, f"{obj} real time")

        pairs = run_realtime_block(config, obj, config.modes[0], args.url, not args.no_start_trials, report)
        result.records.extend(record for record, _ in pairs)
        result.trials.extend(trial for _, trial in pairs)
    return result
