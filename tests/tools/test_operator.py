"""``ait rig reset``: an operator clears a fault the servo leaves alone, on the real emulator and servo."""

import signal
import subprocess
import time

import lcm
import pytest

from ait import msgs
from tests.fixtures.bus import Heartbeats, ait_command, private_url, start_service, stop

pytestmark = pytest.mark.network
WAM = msgs.wam_state_t


def reset(url: str, timeout_s: float = 5.0) -> subprocess.CompletedProcess:
    return subprocess.run([*ait_command(), "rig", "reset", "--url", url, "--timeout-s", str(timeout_s)],
                          capture_output=True, text=True, timeout=timeout_s + 10)


def arm_safety(url: str) -> int:
    lc, states = lcm.LCM(url), []
    lc.subscribe("ARM_STATE", lambda _channel, data: states.append(WAM.decode(data)))
    deadline = time.monotonic() + 2.0
    while not states and time.monotonic() < deadline:
        lc.handle_timeout(100)
    return states[-1].safety


def test_a_watchdog_fault_the_servo_leaves_to_the_operator_is_cleared_by_ait_rig_reset():
    url = private_url()
    heartbeats = Heartbeats(url)
    emulator, servo = start_service("emulator", url), start_service("servo", url)  # the servo's default policy
    try:
        assert heartbeats.wait_for(lambda beats: {"emulator", "servo"} <= beats.keys(), 60.0), "both up"
        assert arm_safety(url) == WAM.SAFETY_ACTIVE
        servo.send_signal(signal.SIGSTOP)  # a servo stalled past the arm's 50 ms watchdog
        time.sleep(0.3)
        servo.send_signal(signal.SIGCONT)
        time.sleep(0.5)
        assert arm_safety(url) == WAM.SAFETY_FAULT_TIMEOUT, "left to the operator"
        result = reset(url)
        assert result.returncode == 0, result.stderr
        assert "the arm is back" in result.stdout and "no WAM_COMMAND for" in result.stdout
        assert arm_safety(url) == WAM.SAFETY_ACTIVE
        again = reset(url)
        assert again.returncode == 0 and "nothing to reset" in again.stdout
    finally:
        stop(servo)
        stop(emulator)


def test_without_a_rig_it_says_so_and_fails():
    result = reset(private_url(), timeout_s=1.0)
    assert result.returncode == 1 and "no ARM_STATE within 1 s" in result.stderr
