"""``ait rig up | check`` as a user runs them: a process that starts the rig and stops it on SIGTERM."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from ait.config_error import EXIT_CONFIG
from tests.fixtures.bus import REPO, ait_command, private_url, stop
from tests.fixtures.output import Lines

pytestmark = pytest.mark.network

LOOP = "import os, time; print('up', os.getpid())\nwhile True: time.sleep(0.1)"


def rig(*args: str, url: str) -> tuple[subprocess.Popen, Lines]:
    """``ait rig ARGS`` with ``url`` as the environment's LCM URL, and its output as it comes."""
    process = subprocess.Popen([*ait_command(), "rig", *args], env={**os.environ, "LCM_DEFAULT_URL": url},
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out = Lines()
    out.follow(process.stdout)
    return process, out


def alive(pid: int) -> bool:
    """Exists and is not a zombie (dead, waiting for the parent it was handed to)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def test_sigterm_stops_every_service_and_what_they_started(compose_file):
    path = compose_file(yaml.safe_dump({"services": {
        "loop": {"command": [sys.executable, "-u", "-c", LOOP], "restart": "always"},
        "shell": {"command": ["sh", "-c", "sleep 60 & echo sleeping $!; wait"]},
    }}))
    launcher, out = rig("up", "--file", str(path), url=private_url())
    pids = [int(m[1]) for m in out.wait_for(r"started \w+ \(pid (\d+)\)", count=2)]
    pids.append(int(out.wait_for(r"shell \| sleeping (\d+)")[0][1]))
    out.wait_for(r"loop +\| up")
    assert stop(launcher, timeout_s=10) == 0, out
    assert not [pid for pid in pids if alive(pid)], f"left running:\n{out}"
    assert out.matches(r"exit codes: loop -15, shell -15")


def test_the_repo_compose_file_runs_a_healthy_monitor():
    url = private_url()
    launcher, out = rig("up", "--file", str(REPO / "compose.yaml"), "--only", "monitor", url=url)
    try:
        health = subprocess.run([*ait_command(), "health", "monitor", "--url", url, "--timeout-s", "30"],
                                capture_output=True, text=True, timeout=40)
        assert health.returncode == 0, f"{health.stderr}\n{out}"
    finally:
        assert stop(launcher, timeout_s=10) == 0, out
    assert out.matches(r"exit codes: monitor 0$")


def test_up_refuses_to_start_when_the_bus_does_not_work(compose_file):
    path = compose_file(yaml.safe_dump({"services": {"loop": {"command": [sys.executable, "-c", LOOP]}}}))
    launcher, out = rig("up", "--file", str(path), url="udpm://239.255.76.67:99999?ttl=0")
    assert launcher.wait(timeout=10) == 1
    out.wait_for("ip route add 224.0.0.0/4 dev lo")
    out.wait_for("error: not starting the rig")
    assert not out.matches("started")


def test_check_says_ok_or_how_to_fix_the_bus():
    check, out = rig("check", url=private_url())
    assert check.wait(timeout=10) == 0
    out.wait_for(r"LCM at udpm://239.255.76.67:\d+\?ttl=0&recv_buf_size=\d+: OK")
    check, out = rig("check", url="udpm://239.255.76.67:99999?ttl=0")
    assert check.wait(timeout=10) == 1
    out.wait_for("ip route add 224.0.0.0/4 dev lo")


def test_up_gives_every_service_the_rig_config_and_starts_the_services_it_names(compose_file, tmp_path):
    show = 'grep -A3 "^monitor:" "$$AIT_RIG_CONFIG"; sleep 60'  # $$: not compose's to expand
    path = compose_file(yaml.safe_dump({"services": {
        "monitor": {"command": ["ait", "run", "monitor"]},
        "trials": {"command": ["ait", "run", "trials"]},  # not among the config's services
        "show": {"command": ["sh", "-c", show]},  # not a rig service: started as compose says
    }}))
    config = tmp_path / "mine.yaml"
    config.write_text("services: [monitor]\nobjects_from: none\nmonitor: {silence_timeout_s: 2.5}\n")
    launcher, out = rig("up", "--file", str(path), "--config", str(config), "--set", "monitor.expected=[servo]",
                        url=private_url())
    try:
        out.wait_for(r"show +\| +expected: \[servo\]", timeout_s=60)
        out.wait_for(r"started monitor")
    finally:
        assert stop(launcher, timeout_s=10) == 0, out
    assert out.matches(f"rig config: {config} with 1 override") and not out.matches("started trials"), out


def test_up_refuses_a_bad_rig_config_and_says_where(compose_file, tmp_path):
    path = compose_file(yaml.safe_dump({"services": {"loop": {"command": [sys.executable, "-c", LOOP]}}}))
    launcher, out = rig("up", "--file", str(path), "--set", "assist.hand.release_threshold=high", url=private_url())
    assert launcher.wait(timeout=60) == EXIT_CONFIG
    out.wait_for("error: not starting the rig: ait rig config: --set: assist.hand.release_threshold: expected a "
                 "number, got 'high'")
    assert not out.matches("started")


@pytest.mark.parametrize("with_subject", [True, False])
def test_up_calibrates_a_missing_decoder_for_the_simulated_subject_or_refuses_without_one(
        compose_file, tmp_path, with_subject):
    """A fresh clone has no decoder file: a rig with the simulated subject calibrates one on the
    subject's profile before anything starts; a rig without it says how to calibrate."""
    stand_in = {"command": ["sh", "-c", "sleep 60"]}  # the launcher's check is all that is tested
    path = compose_file(yaml.safe_dump({"services": {"decoder": stand_in, "subject": stand_in}}))
    services = "[decoder, subject]" if with_subject else "[decoder]"
    config = tmp_path / "rig.yaml"
    config.write_text(f"services: {services}\nobjects_from: none\ndecoder: {{decoder_path: decoders/new.npz}}\n")
    launcher, out = rig("up", "--file", str(path), "--config", str(config), url=private_url())
    decoder = tmp_path / "decoders" / "new.npz"
    if with_subject:
        try:
            out.wait_for(r"started decoder", timeout_s=60)
        finally:
            assert stop(launcher, timeout_s=10) == 0, out
        assert out.matches(f"no decoder at {decoder}: calibrating one on simulated subject_1"), out
        assert decoder.is_file() and decoder.with_suffix(".report.yaml").is_file()
    else:
        assert launcher.wait(timeout=60) == EXIT_CONFIG
        out.wait_for(f"the decoder's file {decoder} is missing; calibrate one with `ait calibrate --out {decoder}`")
        assert not out.matches("started") and not decoder.exists()


def test_a_soak_stopped_by_sigterm_stops_its_rig(compose_file, tmp_path):
    """The soak's launcher runs in a session of its own: SIGTERM to the soak must reach it too, or
    the rig stays up, restarting its services, beside the next one."""
    path = compose_file(yaml.safe_dump({"services": {"monitor": {"command": ["ait", "run", "monitor"]},
                                                     "trials": {"command": ["ait", "run", "trials"]}}}))
    config = tmp_path / "rig.yaml"
    config.write_text("services: [monitor]\nobjects_from: none\n")  # (the soak runs its own trials)
    url = private_url()
    soak, out = rig("soak", "--minutes", "5", "--file", str(path), "--config", str(config), url=url)
    try:
        assert _wait_until(lambda: _processes_on(url, "ait run monitor"), timeout_s=60), out
    finally:
        assert stop(soak, timeout_s=60) == 130, out
    left = _processes_on(url, "ait")
    for pid in left:  # not to leave them running when this fails
        os.kill(pid, signal.SIGKILL)
    out.wait_for("ait rig soak: stopped by SIGTERM, and so is the rig")
    assert not left, out


def _processes_on(url: str, command: str) -> list[int]:
    """The processes with ``url`` as their LCM URL whose command line holds ``command``."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            environment = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if f"LCM_DEFAULT_URL={url}".encode() in environment and command in cmdline and alive(int(pid)):
            found.append(int(pid))
    return found


def _wait_until(condition, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.2)
    return True
