"""Services in separate processes on a real udpm bus (ttl=0)."""

import time

import lcm
import pytest

from ait import msgs
from ait.config_error import EXIT_CONFIG
from tests.fixtures.bus import Heartbeats, metric, private_url, start_service, stop
from tests.fixtures.services import user_command

pytestmark = pytest.mark.network

PINGER, PONGER, LISTENER = (f"tests.fixtures.services:{name}" for name in ("Pinger", "Ponger", "Listener"))


def test_two_processes_exchange_messages_and_a_third_joins_late():
    url = private_url()
    heartbeats = Heartbeats(url)
    pinger, ponger = start_service(PINGER, url), start_service(PONGER, url)
    listener = None
    try:
        assert heartbeats.wait_for(lambda hb: metric(hb.get("pinger"), "answers") >= 10, timeout_s=15), \
            "the pinger got no answers from the ponger"
        answered = metric(heartbeats.latest["pinger"], "answers")
        assert 0 < metric(heartbeats.latest["pinger"], "round_trip_s") < 0.05
        assert heartbeats.wait_for(lambda hb: metric(hb.get("ponger"), "on_command_ms_p50") > 0, timeout_s=5), \
            "the handler's compute time is in the heartbeat"
        assert metric(heartbeats.latest["ponger"], "on_command_ms_p99") < 50

        listener = start_service(LISTENER, url)
        assert heartbeats.wait_for(lambda hb: metric(hb.get("listener"), "targets") >= 10, timeout_s=15), \
            "the late listener heard nothing"
        late = heartbeats.latest["listener"]
        assert metric(late, "commands") >= 10
        assert metric(heartbeats.latest["pinger"], "answers") > answered  # the pair kept going
        assert late.state == msgs.heartbeat_t.STATE_RUNNING and late.pid == listener.pid
    finally:
        codes = [stop(p) for p in (pinger, ponger, listener) if p is not None]
    assert codes == [0] * len(codes), "a service did not stop cleanly on SIGTERM"


def test_a_stopping_service_says_so_in_its_last_heartbeat():
    url = private_url()
    heartbeats = Heartbeats(url)
    ponger = start_service(PONGER, url)
    assert heartbeats.wait_for(lambda hb: "ponger" in hb, timeout_s=15)
    assert stop(ponger) == 0
    assert heartbeats.wait_for(lambda hb: hb["ponger"].state == msgs.heartbeat_t.STATE_STOPPING, timeout_s=3)


def test_a_bad_parameter_is_refused_before_the_service_starts():
    process = start_service("monitor", private_url(), "--set", "silence_timeout_s=soon")
    output, _ = process.communicate(timeout=15)
    assert process.returncode == EXIT_CONFIG, "a configuration error, which no restart mends"
    assert "ait run: --set: silence_timeout_s: expected a number, got 'soon'" in output


def test_a_missing_decoder_file_ends_the_decoder_in_one_line_that_says_what_to_do(tmp_path):
    missing = tmp_path / "subject_9.npz"
    process = start_service("decoder", private_url(), "--set", f"decoder_path={missing}")
    output, _ = process.communicate(timeout=30)
    assert process.returncode == EXIT_CONFIG
    assert "Traceback" not in output
    [line] = [line for line in output.splitlines() if line.startswith("ait run:")]
    assert str(missing) in line and "not a readable decoder file" in line and "ait calibrate --out PATH" in line


def _first_task(fixture: str, name: str, after_s: float) -> msgs.task_stats_t:
    """The figures of the service's first task over a whole second's window, once it has run ``after_s``."""
    url = private_url()
    heartbeats = Heartbeats(url)
    process = start_service(f"tests.fixtures.services:{fixture}", url)
    try:
        assert heartbeats.wait_for(lambda hb: name in hb and hb[name].uptime_s >= after_s, timeout_s=15)
        return heartbeats.latest[name].tasks[0]
    finally:
        assert stop(process) == 0


def test_a_run_longer_than_its_period_skips_deadlines_and_counts_them_as_overruns():
    step = _first_task("Sluggish", "sluggish", after_s=3)
    slow_runs = step.runs // 20  # or one more, as the one-second window falls
    # a 35 ms run started at D passes the deadlines D + 10 and D + 20 entirely: both are skipped,
    # not made up in a burst; D + 30 is still current and runs 5 ms late
    assert 2 * slow_runs <= step.overruns <= 2 * (slow_runs + 1)
    assert 0.004 < step.lateness_max_s < 0.015
    assert step.achieved_hz < 95


def test_a_500_hz_task_runs_within_a_fraction_of_a_millisecond_of_its_deadlines():
    """The loop waits in whole milliseconds with poll() and the last one to the microsecond with
    select(): no wait passes a deadline by the rounding of its timeout."""
    fast = _first_task("RateProbe", "rate_probe", after_s=2)
    assert fast.achieved_hz > 450
    assert fast.lateness_p50_s < 0.0003


def test_messages_are_handled_between_tasks_that_run_back_to_back():
    """A loop that is always behind still handles every command before each step: it used to handle
    messages only while waiting for a deadline, and so never while behind."""
    url = private_url()
    heartbeats = Heartbeats(url)
    behind = start_service("tests.fixtures.services:Behind", url)
    commander = start_service("tests.fixtures.services:Commander", url)
    try:
        assert heartbeats.wait_for(lambda hb: metric(hb.get("behind"), "steps") > 500
                                   and metric(hb.get("commander"), "sent") > 400, timeout_s=20)
        behind_beat, commander_beat = heartbeats.latest["behind"], heartbeats.latest["commander"]
        received, sent = metric(behind_beat, "commands"), metric(commander_beat, "sent")
        assert behind_beat.tasks[0].overruns > 0, "the step is behind, as meant"
        assert metric(behind_beat, "cpu_share") > 0.6 and metric(commander_beat, "cpu_share") < 0.3, \
            "the heartbeat says how much of a core the process took"
        assert metric(behind_beat, "gc_frozen") > 10_000, "what the process held at start is out of the collector's way"
        assert metric(behind_beat, "gc_pause_max_ms") < 10
    finally:
        assert [stop(behind), stop(commander)] == [0, 0]
    assert received >= 0.9 * sent - 200, f"handled {received} of {sent} commands"


def test_a_handler_slower_than_its_messages_still_lets_the_tasks_and_the_heartbeat_run():
    """Before each task the loop handles what waits for a couple of ms, not whatever keeps coming: it
    used to handle up to 100 messages, and a perception swamped by its frames lost heartbeats."""
    url = private_url()
    heartbeats = Heartbeats(url)
    swamped = start_service("tests.fixtures.services:Swamped", url)
    commander = start_service("tests.fixtures.services:Commander", url)
    try:
        assert heartbeats.wait_for(lambda hb: metric(hb.get("swamped"), "commands") > 100, timeout_s=20)
        first, heard = heartbeats.latest["swamped"], heartbeats.heard["swamped"]
        assert heartbeats.wait_for(lambda hb: hb["swamped"].uptime_s >= first.uptime_s + 5, timeout_s=10)
        last, beats = heartbeats.latest["swamped"], heartbeats.heard["swamped"] - heard
    finally:
        assert [stop(swamped), stop(commander)] == [0, 0]
    ticks_hz = (metric(last, "ticks") - metric(first, "ticks")) / (last.uptime_s - first.uptime_s)
    assert beats >= 5, f"{beats} heartbeats in {last.uptime_s - first.uptime_s:.1f} s"
    assert ticks_hz > 15, f"the 20 Hz task ran at {ticks_hz:.1f} Hz"
    assert last.tasks[0].lateness_max_s < 0.1


def test_a_real_time_service_refuses_commands_stamped_far_from_its_clock():
    """A stale or replayed message on the bus, or one from a machine whose clock is off, is counted
    and refused; the ponger answers only the fresh ones."""
    url = private_url()
    heartbeats = Heartbeats(url)
    ponger = start_service(PONGER, url)
    lc, answers = lcm.LCM(url), []
    lc.subscribe("SERVO_TARGET", lambda channel, data: answers.append(msgs.servo_target_t.decode(data).cause_utime))
    try:
        assert heartbeats.wait_for(lambda hb: "ponger" in hb, timeout_s=15)
        sent = []
        for offset_s in (0.0, -5.0, 0.0, 5.0, -3600.0):
            sent.append(time.time_ns() // 1000 + round(offset_s * 1e6))
            lc.publish("USER_COMMAND", user_command(sent[-1]).encode())
            lc.handle_timeout(50)
        refused = lambda hb: {(r.channel, r.reason): r.count for r in hb["ponger"].rejects}  # noqa: E731
        assert heartbeats.wait_for(lambda hb: refused(hb).get(("USER_COMMAND", "utime far from the clock")) == 3,
                                   timeout_s=5), refused(heartbeats.latest)
        while lc.handle_timeout(100) > 0:
            pass
    finally:
        assert stop(ponger) == 0
    assert answers == [sent[0], sent[2]]
