"""``ait calibrate``: the two-step calibration on the simulated rig, in lockstep, written for the
decoder service.

Writes the step-2 OLE decoder to OUT, the step-1 decoder that step 2 drove with beside it
(``.step1.npz``) and the held-out report (``.report.yaml``), then prints the report and the wall
time. The decoder fits ``ait run subject --set profile=P --set session_seed=SEED``; run it with
``ait run decoder --set decoder_path=OUT --set expected_channels=N``. ``--config`` and ``--set``
give the blocks' services their parameters (``servo.key=value``, ``calibration.key=value``); the
session decides the services, each block's mode and targets, the subject and the decoder.
"""

import dataclasses
import sys
import time
from pathlib import Path

import yaml

from ait.bci.population import PROFILES
from ait.calibration.session import Session, calibrate_on_rig, calibration_rig, report_document
from ait.rig.config import RigConfig
from ait.runtime.cli import add_rig_args
from ait.runtime.params import ParamError

PROFILE_BY_NAME = {profile.name: profile for profile in PROFILES}


def add_parser(subparsers) -> None:
    targets = {f.name: f.default for f in dataclasses.fields(Session)}
    parser = subparsers.add_parser("calibrate", help="two-step decoder calibration on the simulated rig (lockstep)")
    parser.add_argument("--profile", choices=PROFILE_BY_NAME, default="subject_1")
    parser.add_argument("--out", type=Path, required=True, help="decoder file to write (.npz)")
    parser.add_argument("--seed", type=int, help="the session (the subject's session_seed) and the blocks' "
                                                 "randomness (default: the config's seed, else 0)")
    parser.add_argument("--step1-targets", type=int, default=targets["step1_targets"],
                        help=f"observation targets (default {targets['step1_targets']})")
    parser.add_argument("--step2-targets", type=int, default=targets["step2_targets"],
                        help=f"targets per assisted block (default {targets['step2_targets']})")
    parser.add_argument("--held-out-targets", type=int, default=targets["held_out_targets"],
                        help=f"targets of the scoring block (default {targets['held_out_targets']})")
    add_rig_args(parser)
    parser.set_defaults(func=calibrate_command)


def report_path(decoder_path: Path) -> Path:
    return decoder_path.with_suffix(".report.yaml")


def step1_path(decoder_path: Path) -> Path:
    return decoder_path.with_suffix(".step1.npz")


def calibrate_command(args) -> int:
    profile = PROFILE_BY_NAME[args.profile]
    try:
        rig = RigConfig.load(args.config, args.overrides, calibration_rig(), fixed=("services", "objects_from"))
    except ParamError as error:
        print(f"ait calibrate: {error}", file=sys.stderr)
        return 2
    seed = rig.seed if args.seed is None else args.seed
    session = Session(step1_targets=args.step1_targets, step2_targets=args.step2_targets,
                      held_out_targets=args.held_out_targets, rig=rig)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    try:
        result = calibrate_on_rig(profile, seed, step1_path(args.out), session)
    except ValueError as error:
        print(f"ait calibrate: {error}", file=sys.stderr)
        return 2
    wall_s = time.perf_counter() - started
    result.step2_decoder.save(args.out)
    document = yaml.safe_dump(report_document(profile, seed, result), sort_keys=False)
    report_path(args.out).write_text(document)
    virtual_s = sum(block.seconds for block in result.blocks)
    print(document, end="")
    print(f"{profile.name}: {virtual_s:.0f} s of rig time in {wall_s:.0f} s wall; decoder in {args.out}, "
          f"report in {report_path(args.out)}")
    return 0
