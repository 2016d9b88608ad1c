"""``ait log``: what a recorded ``.lcmlog`` holds, channel by channel, checked against the contract.

A log says nothing about types; each payload starts with its type's 8-byte fingerprint, which is
matched against every generated type, so a channel carrying the wrong type (a stale binding, a
mistyped channel name) shows up without replaying the log.
"""

import struct
import sys
from collections import Counter
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import lcm

from ait import msgs
from ait.contract import CHANNELS

UNKNOWN = "unknown"
TYPES_BY_FINGERPRINT = {cls._get_packed_fingerprint(): cls for cls in vars(msgs).values()
                        if hasattr(cls, "_get_packed_fingerprint")}


@dataclass
class ChannelSummary:
    name: str
    first_utime: int
    last_utime: int
    count: int = 0
    types: Counter[str] = field(default_factory=Counter)  # type name -> events
    decode_failures: int = 0

    @property
    def type_name(self) -> str:
        return ", ".join(sorted(self.types))

    @property
    def rate_hz(self) -> float | None:
        """Intervals over the channel's own span: a 500 Hz channel reads 500 Hz even if it started
        late in the log; None below two events."""
        span_us = self.last_utime - self.first_utime
        return (self.count - 1) * 1e6 / span_us if span_us > 0 else None

    @property
    def contract_type(self) -> str | None:
        contract = CHANNELS.get(self.name)
        return contract.type.__name__ if contract else None

    @property
    def off_contract(self) -> bool:
        """The contract names this channel, and it carried something else."""
        return self.contract_type is not None and set(self.types) != {self.contract_type}


@dataclass
class LogSummary:
    path: Path
    channels: dict[str, ChannelSummary]
    decoded: bool
    trailing_bytes: int  # after the last complete event: the file ended early

    @property
    def ended_early(self) -> bool:
        return self.trailing_bytes > 0

    @property
    def event_count(self) -> int:
        return sum(c.count for c in self.channels.values())

    @property
    def first_utime(self) -> int | None:
        return min((c.first_utime for c in self.channels.values()), default=None)

    @property
    def last_utime(self) -> int | None:
        return max((c.last_utime for c in self.channels.values()), default=None)

    @property
    def duration_s(self) -> float:
        return (self.last_utime - self.first_utime) / 1e6 if self.channels else 0.0


def summarize(path: Path | str, decode: bool = False) -> LogSummary:
    """Reads the whole log; ``decode`` also decodes every payload whose type is known."""
    path = Path(path)
    path.open("rb").close()  # lcm.EventLog would read a directory as an empty log
    log = lcm.EventLog(str(path), "r")
    channels: dict[str, ChannelSummary] = {}
    end_of_last_event = 0  # lcm.EventLog stops silently at a cut event: the rest tells
    try:
        for event in log:
            end_of_last_event = log.tell()
            summary = channels.get(event.channel)
            if summary is None:
                summary = channels[event.channel] = ChannelSummary(
                    event.channel, first_utime=event.timestamp, last_utime=event.timestamp)
            summary.count += 1
            summary.last_utime = event.timestamp
            message_type = TYPES_BY_FINGERPRINT.get(event.data[:8])
            summary.types[message_type.__name__ if message_type else UNKNOWN] += 1
            if decode and message_type and not _decodes(message_type, event.data):
                summary.decode_failures += 1
        return LogSummary(path, channels, decode, trailing_bytes=log.size() - end_of_last_event)
    finally:
        log.close()


def _decodes(message_type: type, data: bytes) -> bool:
    try:
        message_type.decode(data)
    except (ValueError, struct.error):
        return False
    return True


def format_summary(summary: LogSummary) -> str:
    """The summary as a table; times are seconds since the first event, given once in UTC."""
    lines = [_headline(summary)]
    if summary.channels:
        lines += ["", *_table(summary)]
    lines += [f"! {c.name} carries {c.type_name}, the contract says {c.contract_type}"
              for c in summary.channels.values() if c.off_contract]
    if summary.ended_early:
        lines.append(f"! the file ended early: {summary.trailing_bytes} bytes after the last "
                     f"complete event were not read (truncated, or the logger did not close it)")
    return "\n".join(lines)


def _headline(summary: LogSummary) -> str:
    if not summary.channels:
        return f"{summary.path}: no events"
    start = datetime.fromtimestamp(summary.first_utime / 1e6, UTC)
    channels = f"{len(summary.channels)} channel" + "s" * (len(summary.channels) > 1)
    return (f"{summary.path}: {summary.event_count} events on {channels} over "
            f"{summary.duration_s:.3f} s from {start:%Y-%m-%d %H:%M:%S.%f} UTC")


def _table(summary: LogSummary) -> list[str]:
    def since_start(utime: int) -> str:
        return f"{(utime - summary.first_utime) / 1e6:.3f}"

    rows = [["channel", "type", "count", "rate Hz", "first s", "last s", "failed"]]
    for c in sorted(summary.channels.values(), key=lambda c: c.name):
        rows.append([c.name, c.type_name + " !" * c.off_contract, str(c.count),
                     "-" if c.rate_hz is None else f"{c.rate_hz:.1f}",
                     since_start(c.first_utime), since_start(c.last_utime), str(c.decode_failures)])
    if not summary.decoded:
        rows = [row[:-1] for row in rows]
    widths = [max(map(len, column)) for column in zip(*rows)]
    text_columns = 2  # channel and type left-aligned, numbers right-aligned
    return ["  ".join(cell.ljust(w) if i < text_columns else cell.rjust(w)
                      for i, (cell, w) in enumerate(zip(row, widths))).rstrip() for row in rows]


def run(args) -> int:
    try:
        summary = summarize(args.file, decode=args.decode)
    except OSError as exc:
        print(f"ait log: cannot read {args.file}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    if not summary.channels and summary.ended_early:
        print(f"ait log: {args.file} is not an LCM log: no event in its "
              f"{summary.trailing_bytes} bytes", file=sys.stderr)
        return 1
    print(format_summary(summary))
    return 0


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("log", help="summarize an .lcmlog: channels, types, rates, span")
    parser.add_argument("file", help="log written by lcm-logger (ait record)")
    parser.add_argument("--decode", action="store_true",
                        help="also decode every payload and count those that fail")
    parser.set_defaults(func=run)
