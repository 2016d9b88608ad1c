"""``ait rig chaos``: the real-time rig's services killed in turn while the arm moves, and what each
death cost: how fast the hand stopped (a dead assist, decoder or subject must stop it within
300 ms), how far it went meanwhile, what faulted, and how long the launcher took to have the
service running again; then storms of malformed and of absurd messages on every channel
(:mod:`ait.tools.storm`), and what they cost: crashes, handler errors, arm faults, and the share of
the messages sent on each service's inputs that its heartbeats report refused.

The rig is ``ait rig up`` with the experimenter running trials for as long as the chaos lasts, on a
rig id of its own (``--rig-id``), so it does not disturb a rig already up. Each case waits until the
hand moves (the simulated subject reaching), SIGKILLs the service's process (its heartbeat's pid),
watches the arm for ``WATCH_S`` from WAM_STATE (the arm's own clock, so that the listener's pauses
do not count), and waits for the restarted service's first healthy heartbeat. Motion comes from
the grasp frame's forward kinematics; a speed is taken over ``SPEED_WINDOW_US`` of the arm's time.
The cases that run in lockstep (injected loss, the upstream kills again, adversarial users) are
:mod:`.chaos_lockstep`'s.
"""

import os
import signal
import subprocess
import sys
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ait import msgs
from ait.contract import ARM_FAULTS, CHANNELS
from ait.launcher.soak import Interrupted, _stopped_by_signals
from ait.robot.description import load_description
from ait.runtime.codecs import codec
from ait.runtime.realtime import wall_utime
from ait.runtime.transport import open_lcm, rig_url
from ait.tools.health import HEALTHY_STATES, wait_until_running
from ait.tools.storm import storm
from ait.validation import InvalidMessage, validator
from services import NAMES, load

KILLED = ("servo", "assist", "decoder", "subject", "perception", "camera", "trials", "monitor",
          "emulator")
CASES = ("kill", "malformed", "absurd")
LOCKSTEP_CASES = ("loss", "upstream", "adversarial")  # ait.launcher.chaos_lockstep's
UPSTREAM = ("assist", "decoder", "subject")  # whose death must stop the hand (the servo's: the standby goes on)
STOP_WITHIN_S = 0.3
MOVING_M_S = 0.03  # a case starts once the hand moves this fast
STOPPED_M_S = 0.01  # and the hand has stopped below this
STILL_S = 0.3  # for this long
SPEED_WINDOW_US = 20_000
WATCH_S = 3.0  # the arm watched this long after each kill
MOTION_SPAN_S = 0.5  # the hand's path this long after the kill
MOTION_TIMEOUT_S = 90.0  # for the hand to move before a case
RESTART_TIMEOUT_S = 60.0
START_TIMEOUT_S = 180.0
STORM_BATCH_S = 0.01  # a storm is sent in batches this far apart
HEARTBEAT_WAIT_S = 2.5  # after a storm, for every service's heartbeat to count all of it
WAM = msgs.wam_state_t


# --- what a kill cost, from the arm's samples (pure) -------------------------------------------------

def speeds(t_us: np.ndarray, position_m: np.ndarray, window_us: int = SPEED_WINDOW_US) -> np.ndarray:
    """The hand's speed at each sample, over the ``window_us`` before it (0 for the first ones)."""
    start = np.searchsorted(t_us, t_us - window_us)
    span_s = (t_us - t_us[start]) / 1e6
    distance = np.linalg.norm(position_m - position_m[start], axis=1)
    return np.divide(distance, span_s, out=np.zeros(len(t_us)), where=span_s > 0)


def time_to_stop_s(t_us: np.ndarray, speed_m_s: np.ndarray, kill_us: int, stopped: float = STOPPED_M_S,
                   still_s: float = STILL_S) -> float | None:
    """From the kill to the first sample from which the hand stays below ``stopped`` for ``still_s``
    (the restarted service may move it again later); None if it never does within the samples."""
    moving = np.concatenate([[0], np.cumsum(speed_m_s >= stopped)])  # moving samples before each index
    ends = np.searchsorted(t_us, t_us + round(still_s * 1e6), side="right")  # each still span's end
    for start in np.flatnonzero(t_us >= kill_us):
        end = ends[start]
        if end == len(t_us) and t_us[-1] < t_us[start] + still_s * 1e6:
            return None  # the samples end before the hand could be seen still for long enough
        if moving[end] == moving[start]:
            return (t_us[start] - kill_us) / 1e6
    return None


def path_after_m(t_us: np.ndarray, position_m: np.ndarray, kill_us: int, span_s: float = MOTION_SPAN_S) -> float:
    """The hand's path length over ``span_s`` after the kill."""
    inside = (t_us >= kill_us) & (t_us <= kill_us + span_s * 1e6)
    return float(np.linalg.norm(np.diff(position_m[inside], axis=0), axis=1).sum())


@dataclass
class Case:
    """One kill and what it cost."""

    service: str
    time_to_stop_s: float | None
    path_m: float
    faults: list[str]
    restart_s: float | None
    speed_at_kill_m_s: float


def checked(channel: str, data: bytes):
    """The message, decoded and validated as the runtime does, or None (a storm's)."""
    msg_type = CHANNELS[channel].type
    msg = codec(msg_type).decode(data)
    if msg is None:
        return None
    try:
        validator(msg_type)(msg)
    except InvalidMessage:
        return None
    return msg


# --- the rig, listened to -------------------------------------------------------------------------------

@dataclass
class Listener:
    """WAM_STATE's hand positions (the arm's clock), the heartbeats' pids and states, the trials' events."""

    lc: object
    states: list[tuple[int, np.ndarray, int, str]] = field(default_factory=list)  # utime, hand, safety, reason
    beats: dict[str, msgs.heartbeat_t] = field(default_factory=dict)
    first_healthy: dict[tuple[str, int], float] = field(default_factory=dict)  # (name, pid) -> monotonic s
    faults: list[tuple[int, str]] = field(default_factory=list)  # (utime, reason) as each fault began
    aborted: int = 0
    ended: int = 0
    handler_errors: dict[str, int] = field(default_factory=lambda: defaultdict(int))

    def __post_init__(self):
        from ait.robot.kinematics import grasp_pose  # compiled: not imported by every `ait` command

        description = load_description()
        self.hand_position = lambda q: grasp_pose(description, q)[:3, 3]
        self.lc.subscribe("WAM_STATE", self._on_state)
        self.lc.subscribe("HEARTBEAT|TRIAL_EVENT", self._on_message)

    def _on_state(self, channel, data) -> None:
        state = checked(channel, data)
        if state is None:  # a storm's
            return
        hand = self.hand_position(np.array(state.position))
        self.states.append((state.utime, hand, state.safety, state.safety_reason))
        del self.states[:-5000]  # the last 10 s
        if state.safety in ARM_FAULTS and (not self.faults or self.faults[-1][1] != state.safety_reason):
            self.faults.append((state.utime, state.safety_reason))

    def faults_since(self, utime: int) -> list[str]:
        return sorted({reason for at, reason in self.faults if at >= utime})

    def _on_message(self, channel, data) -> None:
        msg = checked(channel, data)
        if msg is None:
            return
        if channel == "HEARTBEAT":
            beat = msg
            previous = self.beats.get(beat.name)
            if previous is not None and previous.pid == beat.pid:
                self.handler_errors[beat.name] += beat.handler_errors - previous.handler_errors
            self.beats[beat.name] = beat
            if beat.state in HEALTHY_STATES:
                self.first_healthy.setdefault((beat.name, beat.pid), time.monotonic())
        else:
            event = msg
            self.aborted += event.event == msgs.trial_event_t.EVENT_ABORTED
            self.ended += event.event in (msgs.trial_event_t.EVENT_SUCCESS, msgs.trial_event_t.EVENT_FAILURE,
                                          msgs.trial_event_t.EVENT_TIMEOUT)

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.lc.handle_timeout(10)

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        return (np.array([s[0] for s in self.states], dtype=np.int64),
                np.array([s[1] for s in self.states]).reshape(-1, 3))

    def hand_speed(self) -> float:
        t_us, position = self.samples()
        return float(speeds(t_us, position)[-1]) if len(t_us) > 1 else 0.0

    def wait_for_motion(self, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.spin(0.05)
            if self.hand_speed() >= MOVING_M_S:
                return True
        return False

    def restarted_s(self, name: str, old_pid: int, killed_at: float, timeout_s: float) -> float | None:
        """From the kill to the first healthy heartbeat of the service's next process."""
        while time.monotonic() - killed_at < timeout_s:
            heard = [at for (who, pid), at in self.first_healthy.items() if who == name and pid != old_pid
                     and at > killed_at]
            if heard:
                return min(heard) - killed_at
            self.spin(0.05)
        return None

    def commanding_servo(self) -> str | None:
        """Of the servo and its standby, the one whose heartbeat says it commands the arm."""
        for name in ("servo", "servo_standby"):
            beat = self.beats.get(name)
            if beat is not None and dict(zip(beat.metric_names, beat.metric_values)).get("commanding"):
                return name
        return None


def kill_case(listener: Listener, name: str) -> Case | str:
    """One kill of ``name`` mid-motion (``servo``: whichever servo commands the arm): its Case, or
    why there was none."""
    if not listener.wait_for_motion(MOTION_TIMEOUT_S):
        return f"{name}: the hand did not move within {MOTION_TIMEOUT_S:g} s"
    if name == "servo":
        name = listener.commanding_servo() or name
    beat = listener.beats.get(name)
    if beat is None:
        return f"{name}: no heartbeat heard"
    speed = listener.hand_speed()
    kill_us, kill_monotonic = wall_utime(), time.monotonic()
    os.kill(beat.pid, signal.SIGKILL)
    listener.spin(WATCH_S)
    t_us, position = listener.samples()
    faults = listener.faults_since(kill_us)
    restart = listener.restarted_s(name, beat.pid, kill_monotonic, RESTART_TIMEOUT_S)
    return Case(name, time_to_stop_s(t_us, speeds(t_us, position), kill_us), path_after_m(t_us, position, kill_us),
                faults, restart, speed)


@dataclass
class Storm:
    """One storm and what it cost."""

    kind: str
    sent: dict[str, int]  # per channel
    refused_share: dict[tuple[str, str], float]  # (service, input channel) -> refused / sent
    crashed: list[str]
    handler_errors: int
    faults: list[str]
    refused_heartbeats: float  # the monitor's count of heartbeats with unregistered names
    rate_hz: float


def _rejects(beat: msgs.heartbeat_t) -> dict[str, int]:
    counts = defaultdict(int)
    for reject in beat.rejects:
        counts[reject.channel] += reject.count
    return counts


def _metric(beat: msgs.heartbeat_t | None, name: str) -> float:
    return dict(zip(beat.metric_names, beat.metric_values)).get(name, 0.0) if beat is not None else 0.0


def storm_case(listener: Listener, kind: str, count: int, rate_hz: float, seed: int) -> Storm:
    """``count`` messages of ``kind`` at ``rate_hz`` round every channel, while the trials go on."""
    before = dict(listener.beats)
    errors_before = sum(listener.handler_errors.values())
    sent: dict[str, int] = defaultdict(int)
    started, started_us = time.monotonic(), wall_utime()
    batch = max(1, round(rate_hz * STORM_BATCH_S))
    for index, (channel, payload) in enumerate(storm(kind, count, np.random.default_rng(seed))):
        listener.lc.publish(channel, payload)
        sent[channel] += 1
        if index % batch == batch - 1:
            wait = started + (index + 1) / rate_hz - time.monotonic()
            listener.spin(max(wait, 0.0)) if wait > 0 else listener.lc.handle_timeout(0)
    rate = count / (time.monotonic() - started)
    listener.spin(HEARTBEAT_WAIT_S)
    after = listener.beats
    shares = {}
    for name, old in before.items():
        new = after.get(name)
        if new is None or new.pid != old.pid or name not in NAMES:
            continue
        old_rejects, new_rejects = _rejects(old), _rejects(new)
        for channel in {i.channel for i in load(name).inputs}:
            if sent.get(channel):
                shares[name, channel] = (new_rejects[channel] - old_rejects[channel]) / sent[channel]
    crashed = sorted(name for name, old in before.items() if name in after and after[name].pid != old.pid)
    faults = listener.faults_since(started_us)
    refused = (_metric(after.get("monitor"), "heartbeats_refused")
               - _metric(before.get("monitor"), "heartbeats_refused"))
    return Storm(kind, dict(sent), shares, crashed, sum(listener.handler_errors.values()) - errors_before, faults,
                 refused, rate)


# --- the report ---------------------------------------------------------------------------------------------

def fault_kind(reason: str) -> str:
    """An arm fault's reason without its figures: "J7 over-speed" for "J7 at 2.54 rad/s (limit 2.50)",
    "J2 torque" for "J2 commanded 95.0 N m", "no WAM_COMMAND" for "no WAM_COMMAND for 51 ms"."""
    if " rad/s " in reason:
        return reason.split(" at ")[0] + " over-speed"
    if " commanded " in reason:
        return reason.split(" commanded ")[0] + " torque"
    return reason.split(" for ")[0]


def _span(values: list[float], unit: str, scale: float = 1.0) -> str:
    if not values:
        return "-"
    digits = 1 if unit == "s" else 0
    return f"{scale * float(np.median(values)):.{digits}f} / {scale * max(values):.{digits}f} {unit}"


def report(cases: list[Case], skipped: list[str], listener: Listener) -> str:
    lines = [f"{'killed':<14} {'n':>2}  {'stop p50/max':>16}  {'path 0.5 s p50/max':>18}  {'restart p50/max':>16}  "
             f"faults"]
    for name in dict.fromkeys(case.service for case in cases):
        mine = [case for case in cases if case.service == name]
        stops = [case.time_to_stop_s for case in mine if case.time_to_stop_s is not None]
        never = len(mine) - len(stops)
        stop = _span(stops, "ms", 1e3) + (f" ({never} went on)" if never else "")
        if name in UPSTREAM:
            late = sum(s > STOP_WITHIN_S for s in stops) + never
            stop += " ok" if not late else f" {late} over {STOP_WITHIN_S * 1e3:.0f} ms"
        faults = defaultdict(int)
        for case in mine:
            for reason in case.faults:
                faults[fault_kind(reason)] += 1
        lines.append(f"{name:<14} {len(mine):>2}  {stop:>16}  {_span([c.path_m for c in mine], 'mm', 1e3):>18}  "
                     f"{_span([c.restart_s for c in mine if c.restart_s is not None], 's'):>16}  "
                     + (", ".join(f"{reason} x{n}" for reason, n in faults.items()) or "none"))
    lines.append(f"trials: {listener.ended} ended, {listener.aborted} aborted by the rig and run again")
    errors = {name: n for name, n in listener.handler_errors.items() if n}
    lines.append("handler errors: " + (", ".join(f"{name} {n}" for name, n in errors.items()) or "none"))
    lines.extend(f"skipped: {reason}" for reason in skipped)
    return "\n".join(lines) + "\n"


REFUSED_AT_LEAST = 0.95


def storm_report(result: Storm) -> str:
    worst = sorted(result.refused_share.items(), key=lambda item: item[1])[:3]
    below = [key for key, share in result.refused_share.items() if share < REFUSED_AT_LEAST]
    return (f"storm of {result.kind} messages: {sum(result.sent.values())} sent at {result.rate_hz:.0f}/s over "
            f"{len(result.sent)} channels; crashes: {', '.join(result.crashed) or 'none'}; handler errors: "
            f"{result.handler_errors}; arm faults: {', '.join(result.faults) or 'none'}; refused on each service's "
            f"inputs: lowest " + ", ".join(f"{share:.1%} ({name} {channel})" for (name, channel), share in worst)
            + f"; {len(below)} of {len(result.refused_share)} inputs under {REFUSED_AT_LEAST:.0%}"
            + f"; heartbeats the monitor refused: {result.refused_heartbeats:.0f}\n")


def chaos(args, compose_path: Path) -> int:
    """The real-time cases of ``args.cases`` on a rig of their own, then the lockstep ones; the reports."""
    if unknown := [case for case in args.cases if case not in (*CASES, *LOCKSTEP_CASES)]:
        print(f"ait rig chaos: no case {', '.join(unknown)}; the cases are {', '.join((*CASES, *LOCKSTEP_CASES))}",
              file=sys.stderr)
        return 2
    logs = compose_path.parent / "logs"
    logs.mkdir(exist_ok=True)
    stamp = time.strftime("chaos-%Y%m%d-%H%M%S")
    status = realtime_chaos(args, compose_path, logs / f"{stamp}.out") if set(args.cases) & set(CASES) else 0
    if status == 0 and set(args.cases) & set(LOCKSTEP_CASES):
        from ait.launcher.chaos_lockstep import lockstep_chaos

        status = lockstep_chaos(args, logs / stamp)
    return status


def realtime_chaos(args, compose_path: Path, output: Path) -> int:
    """Every service of ``args.services`` killed ``args.repeats`` times mid-motion, then the storms; the report."""
    url = rig_url(args.rig_id)
    env = {**os.environ, "AIT_RIG_ID": str(args.rig_id), "LCM_DEFAULT_URL": ""}
    with open(output, "w") as rig_output, _stopped_by_signals():
        launcher = subprocess.Popen(
            [sys.executable, "-m", "ait.cli", "rig", "up", "--file", str(compose_path), "--except", "logger",
             *(("--config", str(args.config)) if args.config else ()), "--set", "trials.trials=100000",
             *[arg for item in args.overrides for arg in ("--set", item)]],
            cwd=compose_path.parent, env=env, stdout=rig_output, stderr=subprocess.STDOUT, start_new_session=True)
        cases: list[Case] = []
        skipped: list[str] = []
        try:
            listener = Listener(open_lcm(url))
            wait_until_running(args.services, START_TIMEOUT_S, url, alive=lambda: launcher.poll() is None)
            listener.spin(5.0)
            for _ in range(args.repeats if "kill" in args.cases else 0):
                for name in args.services:
                    case = kill_case(listener, name)
                    (cases.append if isinstance(case, Case) else skipped.append)(case)
                    print(f"chaos: {describe(case)}", file=sys.stderr, flush=True)
            storms = [storm_case(listener, kind, args.storm_messages, args.storm_rate, seed)
                      for seed, kind in enumerate(kind for kind in ("malformed", "absurd") if kind in args.cases)]
        except RuntimeError as error:
            print(f"ait rig chaos: {error}; the rig's output: {output}", file=sys.stderr)
            return 2
        except Interrupted as signal_name:
            print(f"ait rig chaos: stopped by {signal_name}; the rig's output: {output}", file=sys.stderr)
            return 130
        finally:
            os.killpg(launcher.pid, signal.SIGTERM)
            launcher.wait(30)
    if cases or skipped:
        print(report(cases, skipped, listener), end="")
    for result in storms:
        print(storm_report(result), end="")
    print(f"the rig's output: {output}")
    return 0


def describe(case: Case | str) -> str:
    if isinstance(case, str):
        return case
    stop = "never" if case.time_to_stop_s is None else f"{case.time_to_stop_s * 1e3:.0f} ms"
    restart = "never" if case.restart_s is None else f"{case.restart_s:.1f} s"
    return (f"{case.service} killed at {case.speed_at_kill_m_s * 100:.1f} cm/s: stopped after {stop}, "
            f"{case.path_m * 1e3:.0f} mm in {MOTION_SPAN_S:g} s, faults {case.faults or 'none'}, running again "
            f"after {restart}")
