"""``ait rig soak``: the rig in real time for minutes, with the experimenter's ARAT blocks, and what
a lab needs to trust it: WAM_STATE's rate at the logger, the servo's step latency, the emulator's
lateness and overruns, arm faults by cause, CPU per service, the log's growth, latency per hop and
the trials' outcomes.

The rig is ``ait rig up`` without its own experimenter; the soak starts ``ait run trials`` for one
object after another (a block of ``--trials`` each), round the objects until the time is up, all on
one rig config (``ait rig config``'s). It hears the heartbeats and the trials' events as they come;
rates, faults and latencies come afterwards from the rig's own log (lcm-logger stamps each message
as it arrives, in C: a Python listener's pauses would show as the rig's), over the soak's span.
The whole rig's CPU is every process of the launcher's session; the rig's output is kept beside
its log.
"""

import contextlib
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import lcm
import numpy as np

from ait import msgs
from ait.contract import ARM_FAULTS
from ait.rig.config import RigConfig
from ait.runtime.realtime import wall_utime
from ait.runtime.transport import open_lcm
from ait.study.protocols import PROTOCOLS
from ait.tools.health import wait_until_running
from ait.tools.latency import TYPES, Hops, hop_figures, table
from ait.tools.losses import Losses
from services import load

ARAT_OBJECTS = PROTOCOLS["arat"].objects
WAM = msgs.wam_state_t
ENDINGS = {msgs.trial_event_t.EVENT_SUCCESS: "success", msgs.trial_event_t.EVENT_FAILURE: "failure",
           msgs.trial_event_t.EVENT_TIMEOUT: "timeout", msgs.trial_event_t.EVENT_ABORTED: "aborted (run again)"}
START_TIMEOUT_S = 180.0  # for every service to run: the first start of perception builds its templates
SETTLE_S = 3.0  # from every service running to the first block
LIVE = ("HEARTBEAT", "TRIAL_EVENT")  # heard as they come; the rest is read from the log


class TorqueAges:
    """How many steps after its state each applied torque came: 1 is the loop lockstep runs (the
    torque computed from one state applied at the next step); more, a command that came late and
    a step that applied an older one again."""

    KEPT = 2000  # recent states and commands remembered

    def __init__(self):
        self.steps = Counter()  # steps between a torque's state and the state that applied it -> count
        self._state_index: dict[int, int] = {}  # WAM_STATE utime -> its sequence number
        self._computed_from: dict[int, int] = {}  # WAM_COMMAND utime -> its state_utime
        self._states = 0

    def on_command(self, command: msgs.wam_command_t) -> None:
        _remember(self._computed_from, command.utime, command.state_utime, self.KEPT)

    def on_state(self, state: msgs.wam_state_t) -> None:
        self._states += 1
        _remember(self._state_index, state.utime, self._states, self.KEPT)
        source = self._computed_from.get(state.command_utime)
        if source in self._state_index:
            self.steps[self._states - self._state_index[source]] += 1

    def summary(self) -> str:
        total = sum(self.steps.values())
        if not total:
            return "none measured"
        shares = [(f"{n} step{'s' if n > 1 else ''}", self.steps[n]) for n in (1, 2)]
        shares.append(("3 or more", sum(c for n, c in self.steps.items() if n >= 3)))
        return ", ".join(f"{label} {100 * count / total:.2f} %" for label, count in shares) + f" ({total})"


def _remember(mapping: dict, key, value, kept: int) -> None:
    mapping[key] = value
    if len(mapping) > kept:
        del mapping[next(iter(mapping))]  # the oldest


@dataclass
class Observed:
    """What the soak saw on the bus, filled as it listens."""

    states_per_second: Counter = field(default_factory=Counter)  # wall second -> WAM_STATEs
    hops: Hops = field(default_factory=Hops)
    faults: Counter = field(default_factory=Counter)  # (kind, first words of the reason) -> count
    fault_log: list[str] = field(default_factory=list)  # each fault: when, in which trial, why
    trials: Counter = field(default_factory=Counter)  # (object, ending) -> count
    cpu_shares: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    task_windows: dict[tuple[str, str], list] = field(default_factory=lambda: defaultdict(list))
    gc_pause_ms: Counter = field(default_factory=Counter)  # service -> its longest collection pause
    handler_ms: Counter = field(default_factory=Counter)  # (service, handler, p99 or max) -> the worst window's
    losses: Losses | None = None  # from the log, when read
    torque_ages: TorqueAges = field(default_factory=TorqueAges)
    _safety: int = WAM.SAFETY_IDLE
    _first_us: int | None = None
    _trial: str = "before the first trial"

    def on_message(self, channel: str, data: bytes, arrival_us: int) -> None:
        if self._first_us is None:
            self._first_us = arrival_us
        if channel == "WAM_STATE":
            state = WAM.decode(data)
            self.states_per_second[arrival_us // 1_000_000] += 1
            if state.safety in ARM_FAULTS and state.safety != self._safety:
                self.faults[ARM_FAULTS[state.safety], _cause(state.safety_reason)] += 1
                self.fault_log.append(f"{(arrival_us - self._first_us) / 1e6:.1f} s in, {self._trial}: "
                                      f"{state.safety_reason}")
            self._safety = state.safety
            self.hops.add(channel, arrival_us, state)
            self.torque_ages.on_state(state)
        elif channel == "WAM_COMMAND":
            command = msgs.wam_command_t.decode(data)
            self.hops.add(channel, arrival_us, command)
            self.torque_ages.on_command(command)
        elif channel in TYPES:
            self.hops.add(channel, arrival_us, TYPES[channel].decode(data))
        elif channel == "TRIAL_EVENT":
            event = msgs.trial_event_t.decode(data)
            if event.event == msgs.trial_event_t.EVENT_START:
                self._trial = f"in a trial of {event.object}"
            if event.event in ENDINGS:
                self.trials[event.object, ENDINGS[event.event]] += 1
                self._trial = f"after a trial of {event.object} ({ENDINGS[event.event]})"
        elif channel == "HEARTBEAT":
            beat = msgs.heartbeat_t.decode(data)
            metrics = dict(zip(beat.metric_names, beat.metric_values))
            if "cpu_share" in metrics:
                self.cpu_shares[beat.name].append(metrics["cpu_share"])
            self.gc_pause_ms[beat.name] = max(self.gc_pause_ms[beat.name], metrics.get("gc_pause_max_ms", 0.0))
            for name, value in metrics.items():
                handler, _, figure = name.rpartition("_ms_")
                if figure in ("p99", "max"):
                    key = (beat.name, handler, figure)
                    self.handler_ms[key] = max(self.handler_ms[key], value)
            for task in beat.tasks:
                self.task_windows[beat.name, task.name].append(task)

    @property
    def trials_ended(self) -> int:
        return sum(self.trials.values())


def _cause(reason: str) -> str:
    """A fault's reason without its numbers ("J7 at -2.60 rad/s (limit 2.50)" -> "J7 over speed")."""
    words = reason.split()
    if "rad/s" in reason and words:
        return f"{words[0]} over speed"
    return " ".join(w for w in words if not any(c.isdigit() for c in w)) or "unknown"


def percentiles_ms(values_us, points=(50, 99, 99.9)) -> str:
    ms = np.asarray(values_us, dtype=float) / 1e3
    if not len(ms):
        return "none measured"
    parts = [f"p{p:g} {np.percentile(ms, p):.2f}" for p in points]
    return ", ".join([*parts, f"max {ms.max():.2f} ms"]) + f" ({len(ms)})"


def losses_line(losses: Losses) -> str:
    figures = losses.figures()
    lost = {name: (published, published - logged) for name, (published, logged) in figures.items()
            if published != logged}
    total = sum(published for published, _ in figures.values())
    line = ("messages lost (each service's count of what it published against the log's): "
            + (", ".join(f"{name} {n} of {published}" for name, (published, n) in lost.items()) if lost
               else f"none of {total}"))
    return line + (f"; not counted: {', '.join(losses.uncounted)}" if losses.uncounted else "")


def report(seen: Observed, minutes: float, rig_cpu_share: float | None, log_mb_s: float | None) -> str:
    """The soak's figures, as text."""
    rates = np.array([n for _, n in sorted(seen.states_per_second.items())[1:-1]])  # whole seconds only
    lines = [f"soak: {minutes:g} min of the rig in real time, {seen.trials_ended} trials ended"]
    if len(rates):
        lines.append(f"WAM_STATE at the logger: {rates.mean():.1f} Hz mean, 1 s windows p50 {np.median(rates):.0f} "
                     f"min {rates.min():.0f}")
    servo = seen.hops.latencies_us["WAM_STATE", "WAM_COMMAND"]
    lines.append(f"servo step (a WAM_STATE to the WAM_COMMAND computed from it): {percentiles_ms(servo)}")
    lines.append(f"torques applied, steps after their state (lockstep: always 1): {seen.torque_ages.summary()}")
    if ("servo", "on_wam_state", "max") in seen.handler_ms:
        lines.append(f"  of which the servo's own handler: worst 1 s window's p99 "
                     f"{seen.handler_ms['servo', 'on_wam_state', 'p99']:.2f} ms, longest "
                     f"{seen.handler_ms['servo', 'on_wam_state', 'max']:.2f} ms")
    for (service, task), windows in sorted(seen.task_windows.items()):
        if service == "emulator" and task == "step":
            lines.append(f"emulator step lateness (1 s windows of its heartbeats): p50 "
                         f"{np.median([w.lateness_p50_s for w in windows]) * 1e3:.2f} ms, worst p99 "
                         f"{max(w.lateness_p99_s for w in windows) * 1e3:.2f} ms, worst max "
                         f"{max(w.lateness_max_s for w in windows) * 1e3:.2f} ms; "
                         f"{windows[-1].overruns - windows[0].overruns} overruns")  # counted since its start
    faults = ", ".join(f"{kind} ({cause}) {n}" for (kind, cause), n in sorted(seen.faults.items()))
    lines.append(f"arm faults: {faults or 'none'}")
    lines.extend(f"  {fault}" for fault in seen.fault_log)
    cpu = {name: float(np.mean(shares)) for name, shares in sorted(seen.cpu_shares.items())}
    lines.append("CPU, share of one core (mean of the heartbeats): "
                 + ", ".join(f"{name} {share:.2f}" for name, share in cpu.items())
                 + f"; services {sum(cpu.values()):.2f}"
                 + ("" if rig_cpu_share is None else f"; every process of the rig {rig_cpu_share:.2f}"))
    if seen.gc_pause_ms:
        lines.append("longest garbage collection pause: "
                     + ", ".join(f"{name} {ms:.1f} ms" for name, ms in sorted(seen.gc_pause_ms.items())))
    if log_mb_s is not None:
        lines.append(f"log growth: {log_mb_s:.2f} MB/s")
    if seen.losses is not None:
        lines.append(losses_line(seen.losses))
    lines.append("latency per hop (arrivals at the logger):")
    lines.append(table(hop_figures(seen.hops)).rstrip())
    outcomes = defaultdict(Counter)
    for (obj, ending), n in seen.trials.items():
        outcomes[obj][ending] += n
    lines.append("trials: " + ("; ".join(f"{obj} " + ", ".join(f"{n} {e}" for e, n in sorted(c.items()))
                                         for obj, c in sorted(outcomes.items())) or "none ended"))
    return "\n".join(lines) + "\n"


def session_cpu_s(session_id: int) -> float:
    """CPU seconds of every live process of a session (the launcher and all it started)."""
    total = 0.0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue  # it exited as we looked
        if int(fields[3]) == session_id:  # field 6 of stat: session
            total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime, stime
    return total


def newest_log(folder: Path) -> Path | None:
    logs = sorted(folder.glob("*.lcmlog"), key=lambda p: p.stat().st_mtime)
    return logs[-1] if logs else None


def soak(args, compose_path: Path) -> int:
    """The rig for ``args.minutes`` (after it settles), then its report; 2 when it cannot start."""
    project_dir = compose_path.parent
    with tempfile.TemporaryDirectory(prefix="ait-soak-") as folder:
        config = Path(folder) / "rig.yaml"
        sets = [arg for item in args.overrides for arg in ("--set", item)]
        written = subprocess.run([sys.executable, "-m", "ait.cli", "rig", "config", "--file", str(compose_path),
                                  "--out", str(config), *(("--config", str(args.config)) if args.config else ()),
                                  *sets], capture_output=True, text=True)
        if written.returncode != 0:
            print(f"ait rig soak: {(written.stderr.strip().splitlines() or ['cannot write the config'])[-1]}",
                  file=sys.stderr)
            return 2
        (project_dir / "logs").mkdir(exist_ok=True)
        output = project_dir / "logs" / time.strftime("soak-%Y%m%d-%H%M%S.out")
        with open(output, "w") as rig_output, _stopped_by_signals():
            run = Soak(args, compose_path, config, rig_output)
            try:
                run.listen()
            except RuntimeError as error:  # the rig did not come up
                print(f"ait rig soak: {error}; the rig's output: {output}", file=sys.stderr)
                return 2
            except Interrupted as signal_name:
                print(f"ait rig soak: stopped by {signal_name}, and so is the rig; its output: {output}",
                      file=sys.stderr)
                return 130
            finally:
                run.stop()
    run.read_log()
    print(run.report(), end="")
    print(f"the rig's output: {output}; its log: {run.log}")
    return 0


class Interrupted(Exception):
    """SIGINT or SIGTERM: the soak stops, and stops its rig (a launcher in a session of its own,
    which a signal to the soak alone would leave running, restarting its services)."""


@contextlib.contextmanager
def _stopped_by_signals():
    def interrupt(signum, frame):
        for handled in saved:  # a second Ctrl-C must not cut short the stopping that follows
            signal.signal(handled, signal.SIG_IGN)
        raise Interrupted(signal.Signals(signum).name)

    saved = {signum: signal.signal(signum, interrupt) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for signum, handler in saved.items():
            signal.signal(signum, handler)


class Soak:
    """The rig started, listened to while the experimenter's blocks go round the objects, stopped."""

    def __init__(self, args, compose_path: Path, config: Path, rig_output):
        self.args, self.config, self.project_dir = args, config, compose_path.parent
        # what each service publishes, to count what the log lost (read now: the config is temporary)
        self.outputs = {name: load(name).outputs for name in (*RigConfig.load(config).names, "trials")}
        self.launcher = subprocess.Popen(
            [sys.executable, "-m", "ait.cli", "rig", "up", "--file", str(compose_path), "--config", str(config),
             "--except", "trials"], cwd=self.project_dir, stdout=rig_output, stderr=subprocess.STDOUT,
            start_new_session=True)
        self.seen = Observed()
        self.measuring = False
        self.experimenter: subprocess.Popen | None = None
        self.lc = open_lcm(args.url)
        self.lc.subscribe("HEARTBEAT|TRIAL_EVENT", self._on_message)
        self.span_us = (0, 0)
        self.log: Path | None = None
        self.rig_cpu_share: float | None = None
        self.log_mb_s: float | None = None

    def _on_message(self, channel: str, data: bytes) -> None:
        if self.measuring:
            self.seen.on_message(channel, data, wall_utime())

    def listen(self) -> None:
        wait_until_running(set(self.outputs) - {"trials"}, START_TIMEOUT_S, self.args.url,
                           alive=lambda: self.launcher.poll() is None)
        settled = time.monotonic() + SETTLE_S
        while time.monotonic() < settled and self.launcher.poll() is None:
            self._handle()
        self.measuring = True
        started, started_us, cpu_s = time.monotonic(), wall_utime(), session_cpu_s(self.launcher.pid)
        self.log = newest_log(self.project_dir / "logs")
        log_bytes = self.log.stat().st_size if self.log else 0
        objects, block_ends_at = _cycle(self.args.objects), 0
        while time.monotonic() < started + self.args.minutes * 60 and self.launcher.poll() is None:
            exited = self.experimenter is not None and self.experimenter.poll() is not None
            if self.seen.trials_ended >= block_ends_at or exited:  # it stays up when its block is done
                self._end_block()
                self.experimenter, block_ends_at = self._block(next(objects)), self.seen.trials_ended + self.args.trials
            self._handle()
        measured_s = time.monotonic() - started
        self.span_us = (started_us, wall_utime())
        self.rig_cpu_share = (session_cpu_s(self.launcher.pid) - cpu_s) / measured_s
        self.log_mb_s = (self.log.stat().st_size - log_bytes) / measured_s / 1e6 if self.log else None

    def stop(self) -> None:
        self._end_block()
        if self.launcher.poll() is None:
            os.killpg(self.launcher.pid, signal.SIGINT)
        self.launcher.wait(timeout=60)

    def read_log(self) -> None:
        """Rates, faults and hops from the logger's stamps over the soak's span."""
        if self.log is None:
            return
        self.seen.losses = Losses(self.outputs)
        events = lcm.EventLog(str(self.log), "r")
        try:
            for event in events:
                if self.span_us[0] <= event.timestamp <= self.span_us[1]:
                    self.seen.losses.add(event.channel, event.data)
                    if event.channel not in LIVE:
                        self.seen.on_message(event.channel, event.data, event.timestamp)
        finally:
            events.close()

    def report(self) -> str:
        return report(self.seen, self.args.minutes, self.rig_cpu_share, self.log_mb_s)

    def _handle(self) -> None:
        if select.select([self.lc.fileno()], [], [], 0.05)[0]:
            self.lc.handle()

    def _end_block(self) -> None:
        if self.experimenter is not None and self.experimenter.poll() is None:
            self.experimenter.terminate()
            self.experimenter.wait(timeout=10)

    def _block(self, obj: str) -> subprocess.Popen:
        """The experimenter for one block of ARAT trials with ``obj``, on the rig's config."""
        sets = ["protocol=arat", f"object={obj}", f"trials={self.args.trials}"]
        return subprocess.Popen([sys.executable, "-m", "ait.cli", "run", "trials", "--config", str(self.config),
                                 *(arg for item in sets for arg in ("--set", item))], cwd=self.project_dir,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _cycle(objects):
    while True:
        yield from objects
