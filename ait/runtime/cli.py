"""``ait run``, ``ait lockstep`` and ``ait services``: running services by name."""

import logging
import sys
from pathlib import Path

from ait.runtime.params import ParamError, build_params, describe, load_config
from ait.runtime.transport import LcmUnavailable
from services import NAMES, load


def add_parser(subparsers) -> None:
    run = subparsers.add_parser("run", help="run one service in real time on the LCM bus")
    run.add_argument("service", help="registered name (see `ait services`) or module:Class")
    _add_param_args(run)
    run.add_argument("--url", help="LCM URL (default: $LCM_DEFAULT_URL or the rig's udpm URL)")
    run.add_argument("--seed", type=int, help="seed of the service's random generator")
    run.set_defaults(func=_run)

    lockstep = subparsers.add_parser("lockstep", help="run services together on a virtual clock")
    lockstep.add_argument("services", nargs="+", help="registered names or module:Class paths")
    _add_param_args(lockstep)
    lockstep.add_argument("--seconds", type=float, required=True, help="virtual time to run")
    lockstep.add_argument("--seed", type=int, default=0)
    lockstep.add_argument("--record", type=Path, help="write every message to this .lcmlog")
    lockstep.set_defaults(func=_lockstep)

    services = subparsers.add_parser("services", help="list the services, their channels and parameters")
    services.set_defaults(func=_services)


def _add_param_args(parser) -> None:
    parser.add_argument("--config", type=Path, help="rig config YAML: one section per service")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a parameter (repeatable; with several services: NAME.KEY=VALUE)")


def _run(args) -> int:
    from ait.runtime.realtime import run_realtime

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s")
    try:
        service_cls, params = _configured(args.service, args.config,
                                          _overrides_for(args.service, args.overrides))
        return run_realtime(service_cls, params, url=args.url, seed=args.seed)
    except (ParamError, LcmUnavailable, KeyError) as exc:
        print(f"ait run: {exc}", file=sys.stderr)
        return 2


def _lockstep(args) -> int:
    from ait.runtime.lockstep import Lockstep

    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(message)s")
    try:
        configured = [_configured(name, args.config, _overrides_for(name, args.overrides))
                      for name in args.services]
    except (ParamError, KeyError) as exc:
        print(f"ait lockstep: {exc}", file=sys.stderr)
        return 2
    with Lockstep(seed=args.seed, record=args.record) as sim:
        for service_cls, params in configured:
            sim.add(service_cls, params)
        sim.run_for(args.seconds)
    print(f"ran {', '.join(args.services)} for {args.seconds} s of virtual time"
          + (f"; log in {args.record}" if args.record else ""))
    return 0


def _configured(name: str, config: Path | None, overrides: list[str]):
    service_cls = load(name)
    section = load_config(config).get(service_cls.name)
    return service_cls, build_params(service_cls.Params, section, overrides, source=str(config or "config"))


def _overrides_for(name: str, overrides: list[str]) -> list[str]:
    """``NAME.KEY=VALUE`` goes to service NAME only; a plain ``KEY=VALUE`` to every service."""
    service_name = load(name).name
    picked = []
    for item in overrides:
        target, dot, rest = item.partition(".")
        if dot and "=" not in target:
            if target == service_name:
                picked.append(rest)
        else:
            picked.append(item)
    return picked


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
            rate = f"parameter {task.hz}" if isinstance(task.hz, str) else f"{task.hz:g} Hz"
            print(f"  task {task.method} @ {rate}")
        for pname, ptype, default, doc in describe(cls.Params):
            print(f"  param {pname} ({ptype}; default {default!r}): {doc}")
    return 0
