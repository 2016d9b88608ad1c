"""``ait rig up | check``: the rig without Docker, started from the same ``compose.yaml``."""

import signal
import sys
from pathlib import Path

from ait.launcher.compose import ComposeError, load_compose
from ait.launcher.supervisor import Supervisor, exit_status
from ait.runtime.transport import LcmUnavailable, bus_url, check_bus

REPO_COMPOSE_FILE = Path(__file__).resolve().parents[2] / "compose.yaml"


def add_parser(subparsers) -> None:
    rig = subparsers.add_parser("rig", help="run the rig's services as local processes, as compose.yaml names them")
    commands = rig.add_subparsers(dest="rig_command", required=True, metavar="COMMAND")

    up = commands.add_parser("up", help="start the services, merge their output, restart them as "
                                        "compose.yaml says, stop them all on Ctrl-C or SIGTERM")
    up.add_argument("--file", type=Path, help="compose file (default: ./compose.yaml, else the repo's)")
    up.add_argument("--only", type=_names, default=(), metavar="A,B", help="start only these services")
    up.add_argument("--except", dest="excluded", type=_names, default=(), metavar="A,B",
                    help="start all services but these")
    up.add_argument("--profile", dest="profiles", action="append", default=[], metavar="NAME",
                    help="also start the services of this compose profile (repeatable), as docker compose --profile")
    up.add_argument("--grace-s", type=float, default=5.0,
                    help="s each service has to stop after SIGTERM before it is killed (default 5)")
    up.set_defaults(func=up_command)

    check = commands.add_parser("check", help="check that LCM carries messages on this host, and say "
                                              "how to fix it when it does not")
    check.add_argument("--url", help="LCM URL (default: $LCM_DEFAULT_URL, else the rig's)")
    check.set_defaults(func=lambda args: 0 if bus_works(args.url) else 1)


def up_command(args) -> int:
    try:
        compose = load_compose(args.file or default_compose_file())
        specs = compose.select(args.only, args.excluded, args.profiles)
    except ComposeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    urls = {spec.environment.get("LCM_DEFAULT_URL") for spec in specs}  # None: the launcher's own
    if not all(bus_works(url) for url in urls):
        print("error: not starting the rig: its services could not talk to each other", file=sys.stderr)
        return 1
    supervisor = Supervisor(specs, cwd=compose.project_dir, grace_s=args.grace_s)
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: supervisor.stop())
    return exit_status(supervisor.run())


def bus_works(url: str | None) -> bool:
    """Prints whether the bus at ``url`` (None: the environment's) works, with any warnings."""
    try:
        warnings = check_bus(url)
    except LcmUnavailable as exc:
        print(f"error: {exc}", file=sys.stderr)
        return False
    print(f"LCM at {bus_url(url)}: OK")
    for warning in warnings:
        print(f"warning: {warning}")
    return True


def default_compose_file() -> Path:
    """``compose.yaml`` in the current folder, else the one at the repo's root."""
    for path in (Path("compose.yaml"), REPO_COMPOSE_FILE):
        if path.is_file():
            return path
    raise ComposeError(f"no compose.yaml in {Path.cwd()} nor at {REPO_COMPOSE_FILE.parent}; "
                       f"give one with --file")


def _names(text: str) -> tuple[str, ...]:
    return tuple(name.strip() for name in text.split(",") if name.strip())
