"""The ``ait`` command: one entry point for everything a user of the rig does.

Each subcommand lives in its own module, which exposes ``add_parser(subparsers)``; modules are
imported when the command line is parsed, so ``ait --help`` stays fast enough to call from scripts.
"""

import argparse
import importlib
import os
import sys

# before numpy loads: the rig's matrices are small, and OpenBLAS's worker threads spun after each
# product for longer than the product took (perception's self filter: 5 ms of CPU a frame, 1.5 with
# one thread); one thread also keeps the sums' order, so results, the same on any machine
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

SUBCOMMANDS = (
    "ait.runtime.cli",      # ait run, ait lockstep, ait services
    "ait.launcher.cli",     # ait rig up | check
    "ait.tools.health",     # ait health
    "ait.tools.record",     # ait record (lcm-logger)
    "ait.tools.logs",       # ait log
    "ait.tools.latency",    # ait latency
    "ait.tools.replay",     # ait replay
    "ait.tools.spy",        # ait spy
    "ait.tools.msggen",     # ait msgs
    "ait.calibration.cli",  # ait calibrate
    "ait.study.cli",        # ait study
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ait", description=__doc__.splitlines()[0])
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in SUBCOMMANDS:
        importlib.import_module(module).add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from ait.runtime.transport import LcmUnavailable  # (loaded by the parser's modules, after OpenBLAS's setting)

    try:
        return args.func(args) or 0
    except LcmUnavailable as exc:  # no bus to run on (a bad AIT_RIG_ID, no multicast): one line, not a traceback
        print(f"ait {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
