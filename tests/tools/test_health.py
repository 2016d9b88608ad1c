"""``ait health``: the compose healthcheck, against a real service, fake heartbeats and silence."""

import subprocess
import threading
import time
from contextlib import contextmanager

import lcm
import pytest

from ait.msgs import heartbeat_t
from tests.fixtures.bus import ait_command, private_url, start_service, stop

pytestmark = pytest.mark.network


def health(name: str, url: str, timeout_s: float) -> subprocess.CompletedProcess:
    return subprocess.run([*ait_command(), "health", name, "--url", url, "--timeout-s", str(timeout_s)],
                          capture_output=True, text=True, timeout=timeout_s + 10)


@contextmanager
def heartbeats(url: str, name: str, state: int, detail: str = ""):
    """Heartbeats of a service that is not there, every 50 ms."""
    beat = heartbeat_t()
    beat.name, beat.pid, beat.state, beat.detail = name, 4242, state, detail
    lc, stopped = lcm.LCM(url), threading.Event()

    def publish():
        while not stopped.wait(0.05):
            lc.publish("HEARTBEAT", beat.encode())

    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    try:
        yield
    finally:
        stopped.set()
        thread.join()


def test_a_running_monitor_is_healthy():
    url = private_url()
    monitor = start_service("monitor", url)
    try:
        result = health("monitor", url, timeout_s=10)
    finally:
        stop(monitor)
    assert result.returncode == 0, result.stderr
    assert f"monitor (pid {monitor.pid}," in result.stdout and "is running" in result.stdout


def test_a_degraded_service_passes_with_a_warning():
    url = private_url()
    with heartbeats(url, "servo", heartbeat_t.STATE_DEGRADED, "WAM_STATE late"):
        result = health("servo", url, timeout_s=3)
    assert result.returncode == 0, result.stderr
    assert "warning: servo (pid 4242, up 0 s) is degraded: WAM_STATE late" in result.stdout


def test_a_service_still_starting_is_unhealthy():
    url = private_url()
    with heartbeats(url, "servo", heartbeat_t.STATE_STARTING):
        result = health("servo", url, timeout_s=1)
    assert result.returncode == 1
    assert "unhealthy: servo (pid 4242, up 0 s) is starting" in result.stderr


def test_silence_is_unhealthy_once_the_timeout_has_passed():
    url = private_url()
    started = time.monotonic()
    with heartbeats(url, "monitor", heartbeat_t.STATE_RUNNING):  # heard, but not the one asked about
        result = health("servo", url, timeout_s=1)
    assert 1 <= time.monotonic() - started < 5
    assert result.returncode == 1
    assert "unhealthy: no heartbeat from servo within 1 s" in result.stderr


def test_waiting_for_a_rig_returns_once_every_service_runs_and_names_those_that_do_not():
    from ait.tools.health import wait_until_running

    url = private_url()
    with heartbeats(url, "servo", heartbeat_t.STATE_RUNNING), heartbeats(url, "camera", heartbeat_t.STATE_DEGRADED):
        wait_until_running(["servo", "camera"], timeout_s=5, url=url)
        with heartbeats(url, "perception", heartbeat_t.STATE_STARTING):
            with pytest.raises(RuntimeError, match="^perception not running within 0.5 s"):
                wait_until_running(["servo", "perception"], timeout_s=0.5, url=url)
        with pytest.raises(RuntimeError, match="the rig exited before assist ran"):
            wait_until_running(["assist"], timeout_s=5, url=url, alive=lambda: False)
