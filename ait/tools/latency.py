"""``ait latency LOG``: how long each hop of the rig takes, from a recorded log.

Every message of a chain names the one that caused it: USER_COMMAND's utime is its bin's,
SERVO_TARGET and WAM_COMMAND carry the user input's utime as ``cause_utime``, WAM_COMMAND the
WAM_STATE it was computed from (``state_utime``), WAM_STATE the WAM_COMMAND its motors applied
(``command_utime``), OBJECTS its camera frame (``frame_utime``). A hop is the time between the
arrivals of the two messages at the logger, one clock for all of them (lcm-logger's receive time
in real time, the virtual clock in a lockstep log); where several messages answer one, the first
counts ("the first WAM_COMMAND that uses a target"). OBJECTS name no SERVO_TARGET: the first
target after them is the one that can use them.
"""

import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import lcm
import numpy as np

from ait import msgs

HOPS = (
    ("NEURAL_BINS", "USER_COMMAND"),
    ("USER_COMMAND", "SERVO_TARGET"),
    ("SERVO_TARGET", "WAM_COMMAND"),
    ("WAM_COMMAND", "WAM_STATE"),
    ("NEURAL_BINS", "WAM_COMMAND"),  # end to end: a bin to the first torque it caused
    ("NEURAL_BINS", "WAM_STATE"),  # ... and to the arm's state that applied that torque
    ("WAM_STATE", "WAM_COMMAND"),  # the servo's step
    ("CAMERA_RGBD", "OBJECTS"),
    ("OBJECTS", "SERVO_TARGET"),
)
HORIZON_US = 10_000_000  # a message unanswered for this long of the log's time has no answer
TYPES = {"NEURAL_BINS": msgs.neural_bins_t, "USER_COMMAND": msgs.user_command_t, "SERVO_TARGET": msgs.servo_target_t,
         "WAM_COMMAND": msgs.wam_command_t, "WAM_STATE": msgs.wam_state_t, "CAMERA_RGBD": msgs.camera_rgbd_t,
         "OBJECTS": msgs.objects_t}


class Waiting:
    """Messages waiting for an answer, by the key the answer names: the first one per key is kept,
    and one unanswered for ``HORIZON_US`` of the log's time is forgotten (a target superseded
    before the servo's next step, a bin lost), so a long log does not fill the memory."""

    def __init__(self):
        self._by_key: dict[int, tuple[int, object]] = {}  # key -> (arrival, what to remember)

    def put(self, key: int, arrival_us: int, value=None) -> None:
        self._by_key.setdefault(key, (arrival_us, value))
        while self._by_key:
            oldest = next(iter(self._by_key))
            if self._by_key[oldest][0] >= arrival_us - HORIZON_US:
                break
            del self._by_key[oldest]

    def take(self, key: int) -> tuple[int, object] | None:
        return self._by_key.pop(key, None)


class Hops:
    """Latencies in us per hop, filled one log event at a time (:meth:`add`, in log order)."""

    def __init__(self):
        self.latencies_us: dict[tuple[str, str], list[int]] = {hop: [] for hop in HOPS}
        self._waiting = {hop: Waiting() for hop in HOPS}  # upstream messages of each hop, unanswered
        self._commands = Waiting()  # WAM_COMMANDs by utime, remembering their cause (a bin's utime)
        self._objects: list[int] = []  # arrivals of OBJECTS that no SERVO_TARGET followed yet

    def add(self, channel: str, arrival_us: int, msg) -> None:
        match channel:
            case "NEURAL_BINS":
                for downstream in ("USER_COMMAND", "WAM_COMMAND", "WAM_STATE"):
                    self._sent(channel, downstream, msg.utime, arrival_us)
            case "USER_COMMAND":
                self._answered("NEURAL_BINS", channel, msg.utime, arrival_us)
                self._sent(channel, "SERVO_TARGET", msg.utime, arrival_us)
            case "SERVO_TARGET":
                self._answered("USER_COMMAND", channel, msg.cause_utime, arrival_us)
                self._sent(channel, "WAM_COMMAND", msg.cause_utime, arrival_us)
                self.latencies_us["OBJECTS", channel].extend(arrival_us - t for t in self._objects)
                self._objects.clear()
            case "WAM_COMMAND":
                self._answered("SERVO_TARGET", channel, msg.cause_utime, arrival_us)
                self._answered("NEURAL_BINS", channel, msg.cause_utime, arrival_us)
                self._answered("WAM_STATE", channel, msg.state_utime, arrival_us)
                self._sent(channel, "WAM_STATE", msg.utime, arrival_us)
                self._commands.put(msg.utime, arrival_us, msg.cause_utime)
            case "WAM_STATE":
                self._answered("WAM_COMMAND", channel, msg.command_utime, arrival_us)
                self._sent(channel, "WAM_COMMAND", msg.utime, arrival_us)
                if (command := self._commands.take(msg.command_utime)) is not None:
                    self._answered("NEURAL_BINS", channel, command[1], arrival_us)
            case "CAMERA_RGBD":
                self._sent(channel, "OBJECTS", msg.utime, arrival_us)
            case "OBJECTS":
                self._answered("CAMERA_RGBD", channel, msg.frame_utime, arrival_us)
                self._objects.append(arrival_us)

    def _sent(self, upstream: str, downstream: str, key: int, arrival_us: int) -> None:
        self._waiting[upstream, downstream].put(key, arrival_us)

    def _answered(self, upstream: str, downstream: str, key: int, arrival_us: int) -> None:
        """The first answer to an upstream message counts; later ones find it gone."""
        if (sent := self._waiting[upstream, downstream].take(key)) is not None:
            self.latencies_us[upstream, downstream].append(arrival_us - sent[0])


@dataclass(frozen=True)
class HopFigures:
    upstream: str
    downstream: str
    count: int
    p50_ms: float
    p99_ms: float
    max_ms: float


def hop_figures(hops: Hops) -> list[HopFigures]:
    """p50 / p99 / max per hop that occurred."""
    figures = []
    for (upstream, downstream), values in hops.latencies_us.items():
        if values:
            ms = np.asarray(values) / 1e3
            figures.append(HopFigures(upstream, downstream, len(ms), float(np.median(ms)),
                                      float(np.percentile(ms, 99)), float(ms.max())))
    return figures


def measure(events: Iterable) -> list[HopFigures]:
    """The hops of a log's events (``lcm.EventLog`` items: channel, timestamp, data)."""
    hops = Hops()
    for event in events:
        msg_type = TYPES.get(event.channel)
        if msg_type is not None:
            try:
                msg = msg_type.decode(event.data)
            except ValueError:
                continue  # a payload of another type: ``ait log`` says which
            hops.add(event.channel, event.timestamp, msg)
    return hop_figures(hops)


def table(figures: list[HopFigures]) -> str:
    lines = [f"{'hop':<30} {'count':>7} {'p50 ms':>8} {'p99 ms':>8} {'max ms':>8}"]
    for f in figures:
        name = f"{f.upstream} -> {f.downstream}"
        lines.append(f"{name:<30} {f.count:>7} {f.p50_ms:>8.2f} {f.p99_ms:>8.2f} {f.max_ms:>8.2f}")
    return "\n".join(lines) + "\n"


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("latency", help="per hop of the rig, p50 / p99 / max latency from an .lcmlog")
    parser.add_argument("log", type=Path, help="log written by lcm-logger (ait record) or ait lockstep --record")
    parser.set_defaults(func=run)


def run(args) -> int:
    try:
        log = lcm.EventLog(str(args.log), "r")
    except OSError as exc:
        print(f"ait latency: {args.log}: {exc}", file=sys.stderr)
        return 2
    try:
        figures = measure(log)
    finally:
        log.close()
    if not figures:
        print(f"ait latency: {args.log}: no hop of the rig in it", file=sys.stderr)
        return 1
    print(table(figures), end="")
    return 0
