"""``ait replay``: a recorded log fed to services in lockstep, to reproduce their output bit for bit
or to see what a changed service (a new decoder file) makes of the same inputs.

The fed channels are, unless named, those the services read and none of them writes (for the
decoder: NEURAL_BINS). Each fed event is published at its log timestamp on a virtual clock that
starts at the first one, after the timers due before it, so services see the recorded inputs in
the recorded order and spacing. What the services publish on their outputs is compared, message
by message in order, with the same channels in the log.
"""

import re
import sys
from dataclasses import dataclass
from pathlib import Path

import lcm

from ait.contract import CHANNELS
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from ait.runtime.cli import add_rig_args, rig_config
from ait.runtime.codecs import codec
from ait.runtime.params import ParamError


class ReplayError(ValueError):
    """A log that cannot be replayed into these services; the message says why."""


@dataclass(frozen=True)
class Comparison:
    """One output channel: the log's messages beside the replay's."""

    channel: str
    recorded: int
    replayed: int
    identical: int  # pairs equal byte for byte, in order

    @property
    def same(self) -> bool:
        return self.recorded == self.replayed == self.identical


def replay(log_path: Path, config: RigConfig, channels: list[str] | None = None,
           record: Path | None = None) -> tuple[int, list[Comparison]]:
    """Feeds the log to the config's services; returns the number of events fed and a comparison per
    output."""
    log = lcm.EventLog(str(log_path), "r")
    try:
        events = list(log)
    finally:
        log.close()
    classes = config.classes
    outputs = list(dict.fromkeys(channel for cls in classes for channel in cls.outputs))
    fed = set(channels or {i.channel for cls in classes for i in cls.inputs} - set(outputs))
    fed_events = [event for event in events if event.channel in fed]
    if not fed_events:
        raise ReplayError(f"{log_path}: no events on {', '.join(sorted(fed)) or 'no channel'}: nothing to feed")
    replayed: dict[str, list[bytes]] = {channel: [] for channel in outputs}
    start_ids = logged_start_ids(event for event in events if event.channel in outputs)
    with compose(config, start_utime=fed_events[0].timestamp, record=record, start_ids=start_ids) as sim:
        for channel in outputs:
            sim.tap(re.escape(channel), lambda channel, data, now: replayed[channel].append(data))
        sim.start()
        for event in fed_events:
            sim.run_until(max(event.timestamp, sim.now))  # a log's clock may step back
            sim.publish(event.channel, event.data)
    recorded = {channel: [e.data for e in events if e.channel == channel] for channel in outputs}
    return len(fed_events), [
        Comparison(channel, len(recorded[channel]), len(replayed[channel]),
                   sum(a == b for a, b in zip(recorded[channel], replayed[channel])))
        for channel in outputs]


def logged_start_ids(events) -> dict[str, int]:
    """Each publisher's start id in these events (its first): the replayed services take theirs, so
    that what they publish can match the log byte for byte."""
    ids: dict[str, int] = {}
    for event in events:
        known = CHANNELS.get(event.channel)
        msg = codec(known.type).decode(event.data) if known else None
        if msg is not None:  # else not a channel of the contract, or not a whole message of its type
            ids.setdefault(msg.publisher, msg.publisher_id)
    return ids


def run(args) -> int:
    try:
        config = rig_config(args)
        fed, comparisons = replay(args.log, config, args.channels, args.record)
    except (ParamError, ReplayError, OSError) as exc:
        print(f"ait replay: {exc}", file=sys.stderr)
        return 2
    print(f"fed {fed} events of {args.log} to {', '.join(config.names)}"
          + (f"; their output in {args.record}" if args.record else ""))
    for c in comparisons:
        print(f"{c.channel}: {c.recorded} in the log, {c.replayed} replayed, {c.identical} identical")
    return 1 if args.check and not all(c.same for c in comparisons) else 0


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("replay", help="feed a recorded .lcmlog to services in lockstep and "
                                                  "compare their output with the log's")
    parser.add_argument("log", type=Path, help="log written by lcm-logger (ait record) or ait lockstep --record")
    parser.add_argument("services", nargs="*", help="registered names or module:Class paths (default: the "
                                                    "config's services)")
    add_rig_args(parser)
    parser.add_argument("--channel", dest="channels", action="append", metavar="CHANNEL",
                        help="feed this channel (repeatable; default: what the services read and do not write)")
    parser.add_argument("--seed", type=int, help="the rig's seed (default: the config's, else 0)")
    parser.add_argument("--record", type=Path, help="write every message of the replay to this .lcmlog")
    parser.add_argument("--check", action="store_true",
                        help="exit 1 unless every output is the log's, byte for byte")
    parser.set_defaults(func=run)
