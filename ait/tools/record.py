"""``ait record``: every channel of the rig into a timestamped ``.lcmlog``, by the real lcm-logger.

The process becomes the native lcm-logger (``exec``), so the SIGTERM that stops a container or the
launcher reaches the logger itself, which then closes its file; the wheel's ``lcm-logger`` script,
a Python wrapper, would not pass it on. It asks for real-time scheduling below the 500 Hz loops, as
a rig's data recorder should: at nice 0 on a busy machine it fell behind and lost messages.
"""

import os
import sys
import time
from pathlib import Path

from ait.runtime.scheduling import raise_priority
from ait.runtime.transport import bus_url, rig_id
from ait.tools.lcm_install import native_binary

LOGGER_PRIORITY = 60  # SCHED_FIFO: below the emulator's 80 and the servo's 70, above every normal process


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("record", help="log every channel to DIR/rig-YYYYmmdd-HHMMSS.lcmlog "
                                                  "(rigN-... for rig AIT_RIG_ID=N) with lcm-logger")
    parser.add_argument("--dir", type=Path, default=Path("logs"),
                        help="folder of the logs, created if missing (default: logs)")
    parser.add_argument("--url", help="LCM URL (default: $LCM_DEFAULT_URL, else the rig's)")
    parser.add_argument("logger_args", nargs="*", metavar="-- LCM_LOGGER_ARGS",
                        help="more lcm-logger options after a --, e.g. -- --channel 'WAM_.*'")
    parser.set_defaults(func=record)


def record(args) -> None:
    url, rig = bus_url(args.url), rig_id()
    args.dir.mkdir(parents=True, exist_ok=True)
    path = args.dir / time.strftime(f"rig{rig or ''}-%Y%m%d-%H%M%S.lcmlog")
    logger = str(native_binary("lcm-logger"))
    print(f"record: {raise_priority(LOGGER_PRIORITY).describe()}", file=sys.stderr, flush=True)  # kept by exec
    os.execv(logger, [logger, f"--lcm-url={url}", *args.logger_args, str(path)])
