"""Two rigs on one host, each with its own AIT_RIG_ID: neither hears the other."""

import os
import random
import select
import signal
import subprocess
import time
from collections import Counter, defaultdict

import lcm
import pytest

from ait import msgs
from ait.runtime.transport import rig_url
from tests.fixtures.bus import REPO, ait_command

pytestmark = [pytest.mark.network, pytest.mark.slow]

# the ground-truth stand-in rig without the user (whose decoder both would make at once on a fresh
# clone) and the assist, so that two fit on two cores: the arm's loop, the objects and the monitor
SERVICES = {"emulator", "servo", "sim_objects", "monitor"}
WINDOW_S = 8.0


class BusWatch:
    """Who publishes heartbeats on one rig's bus, and how many WAM_STATEs it carries."""

    def __init__(self, rig: int):
        self.lc = lcm.LCM(rig_url(rig))
        self.pids: defaultdict[str, set[int]] = defaultdict(set)
        self.emulator: msgs.heartbeat_t | None = None
        self.counts: Counter[str] = Counter()
        self.lc.subscribe("HEARTBEAT", self._on_heartbeat)
        self.lc.subscribe("WAM_STATE", lambda channel, data: self.counts.update([channel]))

    def _on_heartbeat(self, channel: str, data: bytes) -> None:
        beat = msgs.heartbeat_t.decode(data)
        if beat.state == msgs.heartbeat_t.STATE_RUNNING:
            self.pids[beat.name].add(beat.pid)
        if beat.name == "emulator":
            self.emulator = beat


def handle_for(watches: list[BusWatch], seconds: float, until=lambda: False) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and not until():
        ready, _, _ = select.select([w.lc.fileno() for w in watches], [], [], 0.05)
        for watch in watches:
            if watch.lc.fileno() in ready:
                watch.lc.handle()


def test_two_rigs_side_by_side_do_not_hear_each_other(tmp_path):
    rigs = random.sample(range(500, 1000), 2)  # away from the ids a person's rigs take
    env = {key: value for key, value in os.environ.items() if key != "LCM_DEFAULT_URL"}
    watches = [BusWatch(rig) for rig in rigs]
    launchers = [subprocess.Popen(
        [*ait_command(), "rig", "up", "--file", str(REPO / "compose.yaml"), "--set", "objects_from=ground_truth",
         "--only", ",".join(sorted(SERVICES))], env={**env, "AIT_RIG_ID": str(rig)}, cwd=tmp_path,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True) for rig in rigs]
    try:
        handle_for(watches, 90.0, until=lambda: all(set(w.pids) >= SERVICES for w in watches))
        for watch in watches:
            watch.counts.clear()
        handle_for(watches, WINDOW_S)
        heard = [{name: {os.getsid(pid) for pid in pids} for name, pids in w.pids.items()} for w in watches]
    finally:
        for launcher in launchers:
            os.killpg(launcher.pid, signal.SIGINT)
        codes = [launcher.wait(timeout=30) for launcher in launchers]
    for launcher, watch, sessions in zip(launchers, watches, heard):
        assert set(sessions) == SERVICES, "each bus carries its own rig's services, no more"
        assert all(s == {launcher.pid} for s in sessions.values()), \
            f"every heartbeat on a rig's bus comes from that rig's processes: {sessions}"
        assert all(len(pids) == 1 for pids in watch.pids.values()), "one process per service"
        hz, steps_hz = watch.counts["WAM_STATE"] / WINDOW_S, watch.emulator.tasks[0].achieved_hz
        assert 0.8 * steps_hz < hz < 1.2 * steps_hz, \
            f"the bus carries its own emulator's WAM_STATE, {steps_hz:.0f} Hz, no more: {hz:.0f} Hz"
    assert codes == [0, 0]
