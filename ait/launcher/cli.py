"""``ait rig up | config | soak | chaos | check | reset``: the rig without Docker, started from the
same ``compose.yaml``.

``ait rig up`` gives every service one rig config: the file (``--config``, else ``$AIT_RIG_CONFIG``,
else ``config/rig.yaml`` beside the compose file) with the ``--set`` overrides applied, checked
and written out in full by ``ait rig config`` in a process of its own (it imports every service,
which the launcher, running for hours, need not hold), and named to each service by
``$AIT_RIG_CONFIG``. Its ``services`` and ``objects_from`` choose which compose services start, as
compose profiles and ``--only`` / ``--except`` do. Without any config (no file, no overrides) the
compose file alone decides, and the services run on their defaults.
"""

import contextlib
import ctypes
import dataclasses
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

from ait.bci.population import PROFILES
from ait.calibration.quick import write_quick_decoder
from ait.config_error import EXIT_CONFIG
from ait.launcher.chaos import CASES, KILLED, LOCKSTEP_CASES
from ait.launcher.chaos import chaos as chaos_rig
from ait.launcher.chaos_lockstep import LOSSY_CHANNELS
from ait.launcher.compose import ComposeError, ServiceSpec, load_compose
from ait.launcher.soak import ARAT_OBJECTS
from ait.launcher.soak import soak as soak_rig
from ait.launcher.supervisor import Supervisor, exit_status
from ait.rig.config import CONFIG_ENV, RigConfig, running
from ait.runtime.cli import add_rig_args
from ait.runtime.params import ParamError
from ait.runtime.transport import LcmUnavailable, bus_url, check_bus
from ait.tools.operator import add_reset_parser

REPO = Path(__file__).resolve().parents[2]
REPO_COMPOSE_FILE = REPO / "compose.yaml"
DEFAULT_RIG_CONFIG = Path("config") / "rig.yaml"  # beside the compose file
QUICK_CALIBRATION_SESSION = 0  # the session scripts/make_decoder.py calibrates by default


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
    add_rig_args(up)
    up.set_defaults(func=up_command)

    config = commands.add_parser("config", help="print the rig config the services of `ait rig up` get: the "
                                                "file with the overrides applied, checked, every value written")
    config.add_argument("--file", type=Path, help="compose file whose folder holds config/rig.yaml")
    add_rig_args(config)
    config.add_argument("--out", type=Path, help="write it to this file instead of printing it")
    config.set_defaults(func=config_command)

    soak = commands.add_parser("soak", help="run the rig in real time for minutes with the experimenter's ARAT "
                                            "blocks, and report its rates, latencies, faults, CPU and trials")
    soak.add_argument("--minutes", type=float, default=10.0, help="how long to measure, after 15 s to settle "
                                                                  "(default 10)")
    soak.add_argument("--objects", type=_names, default=ARAT_OBJECTS, metavar="A,B",
                      help="ARAT objects, one block each, round and round (default: the five)")
    soak.add_argument("--trials", type=int, default=1, help="trials per block (default 1)")
    soak.add_argument("--file", type=Path, help="compose file (default: ./compose.yaml, else the repo's)")
    soak.add_argument("--url", help="LCM URL to listen on (default: $LCM_DEFAULT_URL, else the rig's)")
    add_rig_args(soak)
    soak.set_defaults(func=lambda args: soak_rig(args, args.file or default_compose_file()))

    chaos = commands.add_parser("chaos", help="kill each service of a rig of its own in turn while the arm moves, "
                                              "and report time to stop, motion, faults and restarts")
    chaos.add_argument("--repeats", type=int, default=5, help="kills of each service, in real time and in the "
                                                              "upstream case (default 5)")
    chaos.add_argument("--services", type=_names, default=KILLED, metavar="A,B",
                       help=f"services to kill, in turn (default {','.join(KILLED)}; servo: the one commanding)")
    chaos.add_argument("--cases", type=_names, default=CASES, metavar="A,B",
                       help=f"what to do to the rig, in order (default {','.join(CASES)}; in lockstep, on "
                            f"rigs of their own: {','.join(LOCKSTEP_CASES)})")
    chaos.add_argument("--storm-messages", type=int, default=100_000, help="messages per storm (default 100000)")
    chaos.add_argument("--storm-rate", type=float, default=5000.0, help="storm messages per second (default 5000)")
    chaos.add_argument("--loss", type=float, default=0.2, help="loss: the share of messages lost (default 0.2)")
    chaos.add_argument("--loss-channels", type=_names, default=LOSSY_CHANNELS, metavar="A,B",
                       help=f"loss: on these channels (default {','.join(LOSSY_CHANNELS)})")
    chaos.add_argument("--loss-trials", type=int, default=3, help="loss: AIT trials per ARAT object (default 3)")
    chaos.add_argument("--adversarial-trials", type=int, default=200, help="adversarial: trials, half DC and half "
                                                                           "AIT (default 200)")
    chaos.add_argument("--adversarial-seconds", type=float, default=20.0, help="adversarial: each trial's length "
                                                                               "(default 20 s)")
    chaos.add_argument("--seed", type=int, default=0, help="the lockstep cases' seed (default 0)")
    chaos.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                       help="the lockstep cases' worker processes (default: one per core)")
    chaos.add_argument("--rig-id", type=int, default=7, help="the chaos rig's own id (AIT_RIG_ID; default 7)")
    chaos.add_argument("--file", type=Path, help="compose file (default: ./compose.yaml, else the repo's)")
    add_rig_args(chaos)
    chaos.set_defaults(func=lambda args: chaos_rig(args, args.file or default_compose_file()))

    check = commands.add_parser("check", help="check that LCM carries messages on this host, and say "
                                              "how to fix it when it does not")
    check.add_argument("--url", help="LCM URL (default: $LCM_DEFAULT_URL, else the rig's)")
    check.set_defaults(func=lambda args: 0 if bus_works(args.url) else 1)

    add_reset_parser(commands)


def up_command(args) -> int:
    try:
        compose = load_compose(args.file or default_compose_file())
    except ComposeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_CONFIG
    with tempfile.TemporaryDirectory(prefix="ait-rig-") as folder:
        config_path = Path(folder) / "rig.yaml"
        configured = rig_config_file(args.config, compose.project_dir) is not None or bool(args.overrides)
        if configured and not write_rig_config(args, compose.path, config_path):
            return EXIT_CONFIG
        try:
            specs = compose.select(args.only, args.excluded, args.profiles,
                                   rig_services=rig_services(config_path) if configured else None)
        except ComposeError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_CONFIG
        urls = {spec.environment.get("LCM_DEFAULT_URL") for spec in specs}  # None: the launcher's own
        if not all(bus_works(url) for url in urls):
            print("error: not starting the rig: its services could not talk to each other", file=sys.stderr)
            return 1
        if configured:
            if not decoder_ready(config_path, compose.project_dir, [spec.name for spec in specs]):
                return EXIT_CONFIG
            specs = [with_rig_config(spec, config_path) for spec in specs]
        supervisor = Supervisor(specs, cwd=compose.project_dir, grace_s=args.grace_s)
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, lambda *_: supervisor.stop())
        return exit_status(supervisor.run())


def config_command(args) -> int:
    try:
        project_dir = (args.file or default_compose_file()).parent
        with stdout_to_stderr():  # PyBullet prints its build time to stdout as the emulator loads
            config = RigConfig.load(rig_config_file(args.config, project_dir), args.overrides)
    except (ComposeError, ParamError) as exc:
        print(f"ait rig config: {exc}", file=sys.stderr)
        return 2
    if args.out:
        args.out.write_text(config.to_yaml())
    else:
        print(config.to_yaml(), end="")
    return 0


@contextlib.contextmanager
def stdout_to_stderr():
    """What native code prints to stdout in the meantime goes to stderr."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        ctypes.CDLL(None).fflush(None)
        os.dup2(saved, 1)
        os.close(saved)


def rig_config_file(path: Path | None, project_dir: Path) -> Path | None:
    """``path``, else ``$AIT_RIG_CONFIG`` (from the project's folder, as compose reads it), else the
    project's config/rig.yaml; None: not even that, the services' defaults."""
    if path is not None:
        return path
    if named := os.environ.get(CONFIG_ENV):
        return project_dir / named
    default = project_dir / DEFAULT_RIG_CONFIG
    return default if default.is_file() else None


def write_rig_config(args, compose_path: Path, out: Path) -> bool:
    """``ait rig config`` in a process of its own, writing ``out``; prints why when it cannot."""
    command = [sys.executable, "-m", "ait.cli", "rig", "config", "--file", str(compose_path),
               "--out", str(out), *(("--config", str(args.config.resolve())) if args.config else ()),
               *(arg for item in args.overrides for arg in ("--set", item))]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:  # its last line says why (before it, what importing the services printed)
        why = result.stderr.strip().splitlines() or [f"ait rig config exited with {result.returncode}"]
        print(f"error: not starting the rig: {why[-1]}", file=sys.stderr)
        return False
    print(f"rig config: {rig_config_file(args.config, compose_path.parent) or 'the defaults'}"
          + (f" with {len(args.overrides)} override(s)" if args.overrides else ""))
    return True


def rig_services(config_path: Path) -> tuple[str, ...]:
    """The services a written rig config runs (read as data: the launcher imports no service)."""
    data = yaml.safe_load(config_path.read_text())
    return running(data["services"], data["objects_from"])


def decoder_ready(config_path: Path, project_dir: Path, starting: list[str]) -> bool:
    """Whether the decoder about to start has its file. On a fresh clone it has none: when the rig's
    subject is simulated, the quick calibration on its profile makes it, as a lab calibrates first;
    a rig without the simulated subject is told how to calibrate."""
    data = yaml.safe_load(config_path.read_text())
    if "decoder" not in starting:
        return True
    path = project_dir / data["decoder"]["decoder_path"]
    if path.exists():
        return True
    if "subject" not in data["services"]:
        print(f"error: not starting the rig: the decoder's file {path} is missing; calibrate one with "
              f"`ait calibrate --out {path}`", file=sys.stderr)
        return False
    profile = {profile.name: profile for profile in PROFILES}[data["subject"]["profile"]]
    print(f"rig: no decoder at {path}: calibrating one on simulated {profile.name} (the quick calibration, "
          f"session {QUICK_CALIBRATION_SESSION})", flush=True)
    write_quick_decoder(path, profile, QUICK_CALIBRATION_SESSION)
    return True


def with_rig_config(spec: ServiceSpec, path: Path) -> ServiceSpec:
    return dataclasses.replace(spec, environment={**spec.environment, CONFIG_ENV: str(path)})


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
