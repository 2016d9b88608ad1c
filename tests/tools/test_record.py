"""``ait record``: the native lcm-logger, stopped by SIGTERM, leaves a complete log."""

import os
import subprocess
import time
from pathlib import Path

import lcm
import pytest

from ait.tools.lcm_install import native_binary
from tests.fixtures.bus import ait_command, private_url, stop

pytestmark = pytest.mark.network


def test_every_message_sent_while_recording_is_in_the_log_after_sigterm(tmp_path):
    url = private_url()
    logs = tmp_path / "logs"
    recorder = subprocess.Popen([*ait_command(), "record", "--dir", str(logs), "--url", url,
                                 "--", "--flush-interval=10"], stdout=subprocess.DEVNULL)
    publisher = lcm.LCM(url)
    try:
        path = _wait_until_recording(logs, publisher)
        assert Path(f"/proc/{recorder.pid}/exe").resolve() == native_binary("lcm-logger").resolve(), \
            "the process must be the native logger, for SIGTERM to reach it"
        if os.geteuid() == 0:
            assert os.sched_getscheduler(recorder.pid) == os.SCHED_FIFO, "a recorder must not fall behind"
        sent = [f"message {i}".encode() for i in range(20)]
        for data in sent:
            publisher.publish("TEST", data)
        time.sleep(0.5)  # what is still in the logger's socket at SIGTERM is not logged
    finally:
        assert stop(recorder) == 0, "lcm-logger did not exit cleanly on SIGTERM"
    assert path.name.startswith("rig-") and path.suffix == ".lcmlog"
    recorded = [event.data for event in lcm.EventLog(str(path), "r") if event.channel == "TEST"]
    assert recorded == sent


def _wait_until_recording(logs, publisher, timeout_s: float = 10.0):
    """The log file, once the logger writes what it hears into it."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        publisher.publish("WARM_UP", b"")
        files = list(logs.glob("*"))
        if files and files[0].stat().st_size > 0:
            return files[0]
        time.sleep(0.02)
    raise AssertionError(f"ait record wrote nothing to {logs} within {timeout_s} s")
