"""The rig in containers, as ``scripts/containers up`` starts it, heard from the host: every channel
the default rig publishes arrives at its contract's rate, and one ARAT trial completes.

Left out of the default run (``long``): run it with ``-m containers -s`` (``-s`` shows its figures).
It needs a Docker engine (``scripts/containers engine`` starts one); the first run builds the image
(about 3.5 minutes on a cold cache, base included), then the rig runs for one to a few minutes: a
trial takes 20 s to its 2-minute limit, and one the arm's fault aborts (it happens in real time, see
the README's Known limits) is run again by the experimenter, up to its ``max_aborts`` in a row. The
rig runs as its own compose project on a private LCM port, so it does not disturb a rig already up;
it is brought down whatever happens.

Rates come from a native ``lcm-logger`` on the host (it stamps each message as it arrives; a Python
listener's pauses would show as the rig's, as ``ait rig soak`` found), over a window after every
service's heartbeat says running. It runs at SCHED_FIFO 10 where it may (below the rig's 500 Hz
loops): at nice 0 on a busy 2-core machine it lost a fifth of every channel that the rig's own
logger got. The heartbeats and the trials' events are also heard live, to know when to go on; what
is checked is in the host's log.
"""

import os
import select
import shutil
import subprocess
import time
from collections import Counter
from datetime import UTC, datetime
from pathlib import Path

import lcm
import pytest

from ait import msgs
from ait.bci.population import PROFILES
from ait.contract import CHANNELS
from ait.launcher.compose import load_compose
from ait.rig.config import RigConfig
from ait.tools.lcm_install import native_binary
from services.trials.scoring import EVENT_NAMES
from tests.fixtures.bus import private_url

pytestmark = [pytest.mark.long, pytest.mark.containers, pytest.mark.network]

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "scripts" / "containers"
PROJECT = "ait-rig-check"
UP_TIMEOUT_S = 900.0       # the image's build on a cold cache (about 3.5 min here) and the containers' start
RUNNING_TIMEOUT_S = 120.0  # from the containers started to every service's heartbeat saying running
WINDOW_S = 30.0            # the rates' window, once every service runs
RATE_TOLERANCE = (0.8, 1.2)  # of the nominal rate
# the BCI chain runs at the subject's bin rate (the contract's rates are subject 2's 50 Hz bins)
BCI_CHAIN = ("NEURAL_BINS", "USER_COMMAND", "SERVO_TARGET", "ASSIST_STATUS")
E = msgs.trial_event_t
ENDINGS = {E.EVENT_SUCCESS: "success", E.EVENT_FAILURE: "failure", E.EVENT_TIMEOUT: "timeout"}


def _engine_problem() -> str | None:
    if not shutil.which("docker"):
        return "no docker client here (scripts/containers engine installs Debian's docker.io)"
    if subprocess.run(["docker", "info"], capture_output=True).returncode != 0:
        return "no Docker engine answers (scripts/containers engine starts one, as root)"
    return None


@pytest.fixture(scope="module")
def engine():
    problem = _engine_problem()
    if problem:
        pytest.skip(problem)


def expected_rates(config: RigConfig) -> dict[str, float]:
    """Every channel with a nominal rate that a service of the rig publishes, at the rate it should."""
    published = {channel for cls in config.classes for channel in cls.outputs}
    profile = {p.name: p for p in PROFILES}[config.params_of("subject").profile]
    rates = {name: CHANNELS[name].rate_hz for name in published if CHANNELS[name].rate_hz and name != "HEARTBEAT"}
    rates.update({name: 1.0 / profile.bin_s for name in BCI_CHAIN if name in rates})
    return rates


class Listener:
    """HEARTBEAT and TRIAL_EVENT, heard live: when each service first said running, the trials' events."""

    def __init__(self, url: str):
        self.lc = lcm.LCM(f"{url}&recv_buf_size=4194304")  # the camera's frames come on the same socket
        self.lc.subscribe("HEARTBEAT|TRIAL_EVENT", self._on_message)
        self.first_running: dict[str, float] = {}
        self.events: list[tuple[float, msgs.trial_event_t]] = []

    def _on_message(self, channel: str, data: bytes) -> None:
        now = time.monotonic()
        if channel == "HEARTBEAT":
            beat = msgs.heartbeat_t.decode(data)
            if beat.state == msgs.heartbeat_t.STATE_RUNNING:
                self.first_running.setdefault(beat.name, now)
        else:
            self.events.append((now, E.decode(data)))

    def handle_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            if select.select([self.lc.fileno()], [], [], min(left, 0.1))[0]:
                self.lc.handle()

    def wait(self, predicate, timeout_s: float) -> bool:
        end = time.monotonic() + timeout_s
        while not predicate() and time.monotonic() < end:
            self.handle_for(0.1)
        return predicate()

    def endings(self) -> list[msgs.trial_event_t]:
        return [event for _, event in self.events if event.event in ENDINGS]

    def aborted(self) -> list[msgs.trial_event_t]:
        return [event for _, event in self.events if event.event == E.EVENT_ABORTED]


def realtime() -> list[str]:
    """The prefix that runs a command at SCHED_FIFO 10, where this process may; else none."""
    if shutil.which("chrt") and subprocess.run(["chrt", "-f", "10", "true"], capture_output=True).returncode == 0:
        return ["chrt", "-f", "10"]
    return []


def read_log(path: Path, start_us: int, end_us: int):
    """Messages per channel and heartbeats per service stamped by the logger within the span, every
    trial event of the log, and when each service's first running heartbeat arrived (wall us)."""
    channels, beats, events, running_us = Counter(), Counter(), [], {}
    log = lcm.EventLog(str(path), "r")
    try:
        for event in log:
            if event.channel == "TRIAL_EVENT":
                events.append(E.decode(event.data))
            elif event.channel == "HEARTBEAT":
                beat = msgs.heartbeat_t.decode(event.data)
                if beat.state == msgs.heartbeat_t.STATE_RUNNING:
                    running_us.setdefault(beat.name, event.timestamp)
                if start_us <= event.timestamp < end_us:
                    beats[beat.name] += 1
            if start_us <= event.timestamp < end_us:
                channels[event.channel] += 1
    finally:
        log.close()
    return channels, beats, events, running_us


def container_starts() -> dict[str, int]:
    """When each of the project's containers started (wall us)."""
    ids = subprocess.run(["docker", "ps", "-q", "--filter", f"label=com.docker.compose.project={PROJECT}"],
                         capture_output=True, text=True, check=True).stdout.split()
    lines = subprocess.run(["docker", "inspect", "--format",
                            '{{index .Config.Labels "com.docker.compose.service"}} {{.State.StartedAt}}', *ids],
                           capture_output=True, text=True, check=True).stdout.splitlines()
    starts = {}
    for name, stamp in (line.split() for line in lines):
        seconds, _, fraction = stamp.rstrip("Z").partition(".")
        at = datetime.fromisoformat(seconds).replace(tzinfo=UTC)
        starts[name] = int(at.timestamp()) * 1_000_000 + int((fraction + "000000")[:6])
    return starts


def describe(event: msgs.trial_event_t) -> str:
    return f"{event.object} {EVENT_NAMES[event.event]} at {event.elapsed_s:.1f} s" + \
        (f" ({event.detail})" if event.detail else "")


def run_script(args: list[str], env: dict, output: Path, timeout_s: float) -> subprocess.CompletedProcess:
    with open(output, "a") as out:
        return subprocess.run([str(SCRIPT), *args], env=env, stdout=out, stderr=subprocess.STDOUT,
                              stdin=subprocess.DEVNULL, timeout=timeout_s, cwd=REPO)


def tail(path: Path, lines: int = 40) -> str:
    return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])


def container_states() -> dict[str, tuple[str, int]]:
    """Each of the project's containers: its state and how often it was restarted."""
    ids = subprocess.run(["docker", "ps", "-aq", "--filter", f"label=com.docker.compose.project={PROJECT}"],
                         capture_output=True, text=True, check=True).stdout.split()
    if not ids:
        return {}
    lines = subprocess.run(["docker", "inspect", "--format",
                            '{{index .Config.Labels "com.docker.compose.service"}} {{.State.Status}} {{.RestartCount}}',
                            *ids], capture_output=True, text=True, check=True).stdout.splitlines()
    return {name: (status, int(restarts)) for name, status, restarts in (line.split() for line in lines)}


def test_the_containerised_rig_publishes_every_channel_at_its_rate_and_completes_a_trial(engine, tmp_path):
    compose = load_compose(REPO / "compose.yaml")
    config = RigConfig.load(REPO / "config" / "rig.yaml")
    started_by_default = [spec for spec in compose.services.values() if not spec.profiles]
    services = sorted(spec.runs for spec in started_by_default if spec.runs)  # those with a heartbeat
    assert set(services) == set(config.names), "docker compose starts the services the rig config names"
    rates = expected_rates(config)

    url = private_url()
    env = {**os.environ, "LCM_DEFAULT_URL": url, "AIT_COMPOSE_PROJECT": PROJECT, "AIT_BUILD_PROGRESS": "plain"}
    output = tmp_path / "containers.out"
    log_path = tmp_path / "host.lcmlog"
    logger = subprocess.Popen([*realtime(), str(native_binary("lcm-logger")), f"--lcm-url={url}&recv_buf_size=4194304",
                               "--quiet", str(log_path)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    listener = Listener(url)
    figures = []
    try:
        run_script(["down", "--timeout", "5"], env, output, 120.0)  # what a run that was killed left
        began = time.monotonic()
        up = run_script(["up", "-d"], env, output, UP_TIMEOUT_S)
        assert up.returncode == 0, f"scripts/containers up -d failed:\n{tail(output)}"
        containers_up = time.monotonic()
        figures.append(f"scripts/containers up -d (the image's build included): {containers_up - began:.0f} s")

        everyone = lambda: set(services) <= set(listener.first_running)  # noqa: E731
        assert listener.wait(everyone, RUNNING_TIMEOUT_S), \
            f"no running heartbeat from {sorted(set(services) - set(listener.first_running))} within " \
            f"{RUNNING_TIMEOUT_S:.0f} s; containers: {container_states()}"
        started_us = container_starts()

        listener.handle_for(5.0)  # the first frames through perception
        window_start_us = time.time_ns() // 1000
        listener.handle_for(WINDOW_S)
        window_end_us = time.time_ns() // 1000

        # one trial to its end; the experimenter starts its first once the subject is there. The arm
        # faults now and then in real time (README, Known limits): the experimenter aborts such a
        # trial and runs it again, up to max_aborts attempts in a row
        trials = config.params_of("trials")
        per_trial_s = trials.time_limit_s + trials.settle_s + trials.inter_trial_s + 5.0
        started = [at for at, event in listener.events if event.event == E.EVENT_START]
        deadline = (started[0] if started else time.monotonic()) + trials.max_aborts * per_trial_s + 30.0
        listener.wait(lambda: listener.endings() or len(listener.aborted()) >= trials.max_aborts,
                      max(deadline - time.monotonic(), 0.0))
        states = container_states()
    finally:
        down = run_script(["down", "--timeout", "20"], env, output, 180.0)
        logger.terminate()
        logger.wait(timeout=10)
        print("\n" + "\n".join(figures))

    channels, beats, events, running_us = read_log(log_path, window_start_us, window_end_us)
    firsts = {name: (running_us[name] - started_us[name]) / 1e6 for name in services if name in running_us}
    all_running_s = (max(running_us[name] for name in firsts) - min(started_us.values())) / 1e6
    print(f"from each container's start to its first running heartbeat at the host (all of them "
          f"{all_running_s:.1f} s after the first container started): "
          + ", ".join(f"{name} {s:.1f} s" for name, s in sorted(firsts.items(), key=lambda kv: kv[1])))
    window_s = (window_end_us - window_start_us) / 1e6
    measured = {name: channels[name] / window_s for name in rates}
    print(f"rates over {window_s:.0f} s at a listener on the host (nominal): "
          + ", ".join(f"{name} {hz:.1f} ({rates[name]:g})" for name, hz in sorted(measured.items())))
    print("heartbeats per second: " + ", ".join(f"{name} {beats[name] / window_s:.2f}" for name in services))
    print("trial events: " + "; ".join(map(describe, events)))

    assert down.returncode == 0, f"scripts/containers down failed:\n{tail(output)}"
    assert container_states() == {}, "the rig's containers are gone"
    assert {name: state for name, state in states.items() if state != ("running", 0)} == {}, \
        "every container still runs, none restarted"
    low, high = RATE_TOLERANCE
    off = {name: f"{hz:.1f} Hz, nominal {rates[name]:g}" for name, hz in measured.items()
           if not low * rates[name] <= hz <= high * rates[name]}
    assert off == {}, f"channels outside {low:.0%}-{high:.0%} of their nominal rate"
    silent = {name: beats[name] / window_s for name in services if beats[name] / window_s < low}
    assert silent == {}, "every service's heartbeat at 1 Hz"

    endings = [event for event in events if event.event in ENDINGS]
    aborted = [event for event in events if event.event == E.EVENT_ABORTED]
    assert endings, f"no trial completed; attempts aborted: {[e.detail for e in aborted]}"
    first = endings[0]
    print(f"the first trial completed: {first.protocol} {first.object}, {ENDINGS[first.event]} at "
          f"{first.elapsed_s:.1f} s; {len([e for e in aborted if e.utime < first.utime])} attempt(s) before "
          f"it aborted by an arm fault")
