"""A control loop's scheduling: SCHED_FIFO where allowed, a raised nice else, and what it got said."""

import os
import subprocess
import sys

import pytest

from ait import msgs
from ait.runtime.scheduling import Scheduling
from tests.fixtures.bus import Heartbeats, metric, private_url, start_service, stop

ASK = ("s = raise_priority(20); print(s.policy, s.priority, os.sched_getscheduler(0) == os.SCHED_FIFO, "
       "os.getpriority(os.PRIO_PROCESS, 0), s.why.replace(' ', '_') or '-')")


def in_child(code: str) -> list[str]:
    """``code`` in a process of its own, so the test runner keeps its own scheduling."""
    setup = "import os, resource; from ait.runtime.scheduling import raise_priority; "
    return subprocess.run([sys.executable, "-c", setup + code], capture_output=True, text=True,
                          check=True).stdout.split()


@pytest.mark.skipif(os.geteuid() != 0, reason="SCHED_FIFO needs root or CAP_SYS_NICE")
def test_with_the_right_to_it_the_process_runs_sched_fifo():
    assert in_child(ASK)[:3] == ["fifo", "20", "True"]


@pytest.mark.skipif(os.geteuid() != 0, reason="drops root to be refused; as a user it is refused anyway")
def test_a_process_without_the_right_keeps_its_scheduling_and_says_why():
    policy, priority, fifo, nice, why = in_child("os.setuid(65534); " + ASK)  # nobody
    assert (policy, fifo, int(priority)) == ("normal", "False", int(nice))
    assert why.startswith("SCHED_FIFO_refused:") and "nice_refused:" in why


def test_what_was_got_is_described_for_the_log_and_the_heartbeat():
    scheduling = Scheduling("nice", -10, "SCHED_FIFO refused: Operation not permitted")
    assert scheduling.describe() == "nice -10 (SCHED_FIFO refused: Operation not permitted)"
    assert scheduling.metrics["rt_priority"] == 0.0
    assert Scheduling("fifo", 80).describe() == "SCHED_FIFO priority 80"


@pytest.mark.network
@pytest.mark.skipif(os.geteuid() != 0, reason="SCHED_FIFO needs root or CAP_SYS_NICE")
def test_the_bus_receive_thread_runs_at_the_loop_priority():
    """LCM hands every message to the loop through a thread of its own; left a normal thread, it
    waited behind the camera and perception, and the arm's watchdog fired with the bus on time."""
    url = private_url()
    heartbeats = Heartbeats(url)
    service = start_service("tests.fixtures.services:PrioritisedPonger", url)
    try:
        assert heartbeats.wait_for(lambda hb: metric(hb.get("prioritised_ponger"), "rt_threads") > 0, timeout_s=15)
        beat = heartbeats.latest["prioritised_ponger"]
        assert beat.state == msgs.heartbeat_t.STATE_RUNNING
        assert (metric(beat, "rt_priority"), metric(beat, "rt_threads")) == (10, 2), "the loop's and the bus's"
    finally:
        assert stop(service) == 0


@pytest.mark.network
def test_a_background_service_runs_below_the_others_and_says_so():
    url = private_url()
    heartbeats = Heartbeats(url)
    service = start_service("tests.fixtures.services:BackgroundPonger", url)
    try:
        assert heartbeats.wait_for(lambda hb: "nice" in hb.get("background_ponger", msgs.heartbeat_t()).metric_names,
                                   timeout_s=15)
        beat = heartbeats.latest["background_ponger"]
        assert (metric(beat, "nice"), metric(beat, "rt_priority")) == (10, 0)
    finally:
        assert stop(service) == 0
