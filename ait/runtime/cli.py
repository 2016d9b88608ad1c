"""``ait run``, ``ait lockstep`` and ``ait services``: running services by name.

``--set`` paths: on ``ait run NAME`` they are the service's own (``key=value``,
``section.key=value``); on ``ait lockstep`` they name the service first (``servo.key=value``,
``assist.hand.key=value``), as on a whole rig or a study.
"""

import dataclasses
import logging
import os
import sys
from pathlib import Path

from ait.config_error import EXIT_CONFIG, ConfigError
from ait.rig.config import CONFIG_ENV, RigConfig, rig_loss, rig_seed
from ait.runtime.params import ParamError, build_params, describe, read_yaml
from ait.runtime.transport import LcmUnavailable
from services import NAMES, load

RUN_SET_HELP = "a parameter of the service: key=value or section.key=value (repeatable; values are YAML)"
RIG_SET_HELP = "a parameter: service.key=value or service.section.key=value (repeatable; values are YAML)"


def add_parser(subparsers) -> None:
    run = subparsers.add_parser("run", help="run one service in real time on the LCM bus")
    run.add_argument("service", help="registered name (see `ait services`) or module:Class")
    run.add_argument("--config", type=Path, help=f"rig config YAML, of which the service reads its own section "
                                                 f"(default: ${CONFIG_ENV}, if set)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE", help=RUN_SET_HELP)
    run.add_argument("--url", help="LCM URL (default: $LCM_DEFAULT_URL or the rig's udpm URL)")
    run.add_argument("--seed", type=int, help="seed of the service's random stream (default: the config's seed, "
                                              "else fresh entropy)")
    run.add_argument("--replay", action="store_true",
                     help="take messages stamped at any time, as a recorded log played by lcm-logplayer brings "
                          "them (else one stamped more than 2 s from this machine's clock is refused)")
    run.set_defaults(func=_run)

    lockstep = subparsers.add_parser("lockstep", help="run services together on a virtual clock")
    lockstep.add_argument("services", nargs="*", help="registered names or module:Class paths (default: the "
                                                      "config's services)")
    add_rig_args(lockstep)
    lockstep.add_argument("--seconds", type=float, required=True, help="virtual time to run")
    lockstep.add_argument("--seed", type=int, help="the rig's seed (default: the config's, else 0)")
    lockstep.add_argument("--record", type=Path, help="write every message to this .lcmlog")
    lockstep.set_defaults(func=_lockstep)

    services = subparsers.add_parser("services", help="list the services, their channels and parameters")
    services.set_defaults(func=_services)


def add_rig_args(parser) -> None:
    """``--config`` and ``--set`` for a command that runs a whole rig."""
    parser.add_argument("--config", type=Path, help="rig config YAML: seed, objects_from, services and a "
                                                    "section per service")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help=RIG_SET_HELP)


def rig_config(args, base: RigConfig | None = None) -> RigConfig:
    """The rig of a command that names its services (``ait lockstep``, ``ait replay``): those
    named, with the parameters of ``--config`` and ``--set``; without names, the config's."""
    if not args.services and args.config is None:
        raise ParamError("name the services to run, or give the rig config whose services run (--config)")
    fixed = ("services", "objects_from") if args.services else ()
    base = base or (RigConfig(services=tuple(args.services), objects_from="none") if args.services else None)
    config = RigConfig.load(args.config, args.overrides, base, fixed)
    return config if args.seed is None else dataclasses.replace(config, seed=args.seed)


def _run(args) -> int:
    from ait.runtime.host import UTIME_WINDOW_US
    from ait.runtime.realtime import run_realtime

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s")
    config_path = args.config or os.environ.get(CONFIG_ENV) or None
    try:
        service_cls = load(args.service)
        data = read_yaml(config_path) if config_path else {}
        params = build_params(service_cls.Params, data.get(service_cls.name), args.overrides, str(config_path),
                              service_cls.name)
        seed = args.seed if args.seed is not None else rig_seed(data, str(config_path))
        return run_realtime(service_cls, params, url=args.url, seed=seed, loss=rig_loss(data, str(config_path)),
                            utime_window_us=None if args.replay else UTIME_WINDOW_US)
    except ConfigError as exc:  # a bad parameter or file, before or as the service starts: no restart mends it
        print(f"ait run: {exc}", file=sys.stderr)
        return EXIT_CONFIG
    except LcmUnavailable as exc:
        print(f"ait run: {exc}", file=sys.stderr)
        return 2


def _lockstep(args) -> int:
    from ait.rig.lockstep import compose

    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(message)s")
    try:
        config = rig_config(args)
    except ParamError as exc:
        print(f"ait lockstep: {exc}", file=sys.stderr)
        return 2
    with compose(config, record=args.record) as sim:
        sim.run_for(args.seconds)
    print(f"ran {', '.join(config.names)} for {args.seconds} s of virtual time"
          + (f"; log in {args.record}" if args.record else ""))
    return 0


def _services(args) -> int:
    for name in NAMES:
        cls = load(name)
        summary = (cls.__doc__ or "").strip().partition("\n")[0]
        print(f"{name}: {summary}")
        for item in cls.inputs:
            print(f"  in   {item.channel} -> {item.handler}")
        for channel in cls.outputs:
            print(f"  out  {channel}")
        for task in cls.periodic:
            rate = f"its parameters' {task.hz}" if isinstance(task.hz, str) else f"{task.hz:g} Hz"
            print(f"  task {task.method} @ {rate}")
        for pname, ptype, default, doc in describe(cls.Params):
            print(f"  param {pname} ({ptype}; default {default!r}): {doc}")
    return 0
