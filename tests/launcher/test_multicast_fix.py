"""On a host without a multicast route, `ait rig check` prints the fix, and the fix works.

Runs in a network namespace of its own (as root), which starts with a loopback and no routes: the
state of a bare container or a machine without a network.
"""

import os
import subprocess
import uuid

import pytest

from tests.fixtures.bus import ait_command

pytestmark = pytest.mark.skipif(os.geteuid() != 0, reason="network namespaces need root")


@pytest.fixture
def bare_host():
    name = f"ait-{uuid.uuid4().hex[:8]}"
    subprocess.run(["ip", "netns", "add", name], check=True)
    try:
        subprocess.run(["ip", "netns", "exec", name, "ip", "link", "set", "lo", "up"], check=True)
        yield lambda *command: subprocess.run(["ip", "netns", "exec", name, *command],
                                              capture_output=True, text=True, timeout=20)
    finally:
        subprocess.run(["ip", "netns", "del", name], check=True)


def test_the_printed_fix_makes_the_bus_work(bare_host):
    broken = bare_host(*ait_command(), "rig", "check")
    assert broken.returncode == 1
    fix = [line.strip() for line in broken.stderr.splitlines() if line.strip().startswith("ip ")]
    assert fix == ["ip link set lo multicast on", "ip route add 224.0.0.0/4 dev lo"]
    for command in fix:
        assert bare_host(*command.split()).returncode == 0
    fixed = bare_host(*ait_command(), "rig", "check")
    assert fixed.returncode == 0, fixed.stderr
    assert ": OK" in fixed.stdout
