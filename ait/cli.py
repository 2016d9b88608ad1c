"""The ``ait`` command: one entry point for everything a user of the rig does.

Each subcommand lives in its own module, which exposes ``add_parser(subparsers)``. A command line
that names a command imports that command's module only: ``ait health``, each container's
healthcheck every 30 s, then costs 0.1 s of CPU, not the 0.5 s of importing everything (ten of them
at once took the camera's frames). ``ait --help`` and a command line without a known command import
them all.
"""

import argparse
import importlib
import os
import sys

# before numpy loads: the rig's matrices are small, and OpenBLAS's worker threads spun after each
# product for longer than the product took (perception's self filter: 5 ms of CPU a frame, 1.5 with
# one thread); one thread also keeps the sums' order, so results, the same on any machine
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

COMMANDS = {  # command: the module that adds its parser (a module may add several)
    "run": "ait.runtime.cli",
    "lockstep": "ait.runtime.cli",
    "services": "ait.runtime.cli",
    "rig": "ait.launcher.cli",  # ait rig up | config | soak | chaos | check | reset
    "health": "ait.tools.health",
    "record": "ait.tools.record",  # lcm-logger
    "log": "ait.tools.logs",
    "latency": "ait.tools.latency",
    "replay": "ait.tools.replay",
    "spy": "ait.tools.spy",
    "msgs": "ait.tools.msggen",
    "calibrate": "ait.calibration.cli",
    "study": "ait.study.cli",
}


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of ``command`` alone, or of every command (None, or a name that is none)."""
    parser = argparse.ArgumentParser(prog="ait", description=__doc__.splitlines()[0])
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    modules = [COMMANDS[command]] if command in COMMANDS else COMMANDS.values()
    for module in dict.fromkeys(modules):
        importlib.import_module(module).add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser(argv[0] if argv else None).parse_args(argv)
    from ait.runtime.transport import LcmUnavailable  # (loaded by the parser's modules, after OpenBLAS's setting)

    try:
        return args.func(args) or 0
    except LcmUnavailable as exc:  # no bus to run on (a bad AIT_RIG_ID, no multicast): one line, not a traceback
        print(f"ait {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
