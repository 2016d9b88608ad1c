import random
import signal
import subprocess
import time

import lcm
import pytest

from ait import msgs
from ait.cli import main
from ait.tools import logs
from ait.tools.lcm_install import native_binary

T0 = 1_700_000_000_000_000  # us


def write_log(path, events):
    log = lcm.EventLog(str(path), "w")
    for utime, channel, data in events:
        log.write_event(utime, channel, data)
    log.close()
    return path


def periodic(channel, message, count, period_us):
    return [(T0 + i * period_us, channel, message.encode()) for i in range(count)]


@pytest.fixture
def known_log(tmp_path):
    return write_log(tmp_path / "known.lcmlog",
                     periodic("WAM_STATE", msgs.wam_state_t(), 11, 2_000)
                     + periodic("HAND_STATE", msgs.hand_state_t(), 5, 25_000))


def test_known_timestamps_give_exact_span_and_rates(known_log):
    summary = logs.summarize(known_log)
    assert (summary.first_utime, summary.last_utime) == (T0, T0 + 100_000)
    assert summary.duration_s == pytest.approx(0.1)
    wam, hand = summary.channels["WAM_STATE"], summary.channels["HAND_STATE"]
    assert (wam.count, wam.type_name, wam.rate_hz) == (11, "wam_state_t", pytest.approx(500.0))
    assert (hand.count, hand.type_name, hand.rate_hz) == (5, "hand_state_t", pytest.approx(40.0))
    assert not summary.ended_early and not wam.off_contract


def test_truncated_file_reports_the_events_read(known_log):
    data = known_log.read_bytes()
    known_log.write_bytes(data[:-5])
    summary = logs.summarize(known_log)
    assert summary.ended_early
    assert summary.event_count == 15


def test_unknown_payload_and_wrong_type_are_flagged(tmp_path):
    path = write_log(tmp_path / "odd.lcmlog", [
        (T0, "MYSTERY", b"not an lcm message"),
        (T0 + 1, "WAM_STATE", msgs.hand_state_t().encode()),
    ])
    channels = logs.summarize(path).channels
    assert channels["MYSTERY"].type_name == logs.UNKNOWN
    assert not channels["MYSTERY"].off_contract  # not in the contract: nothing to compare
    assert channels["WAM_STATE"].off_contract


def test_decode_counts_payloads_that_fail(tmp_path):
    payload = msgs.wam_state_t().encode()
    path = write_log(tmp_path / "cut.lcmlog", [(T0, "WAM_STATE", payload),
                                               (T0 + 1, "WAM_STATE", payload[:20])])
    assert logs.summarize(path, decode=True).channels["WAM_STATE"].decode_failures == 1


def test_cli_prints_channels_and_span(known_log, capsys):
    assert main(["log", str(known_log), "--decode"]) == 0
    out = capsys.readouterr().out
    assert "WAM_STATE" in out and "HAND_STATE" in out and "0.100 s" in out


@pytest.mark.parametrize("make_path", [lambda tmp: tmp / "missing.lcmlog", lambda tmp: tmp],
                         ids=["missing", "directory"])
def test_cli_fails_clearly_on_unreadable_file(tmp_path, make_path, capsys):
    assert main(["log", str(make_path(tmp_path))]) == 1
    assert "cannot read" in capsys.readouterr().err


def test_cli_rejects_a_file_that_is_not_a_log(tmp_path, capsys):
    path = tmp_path / "notes.lcmlog"
    path.write_text("not a log\n" * 10)
    assert main(["log", str(path)]) == 1
    assert "not an LCM log" in capsys.readouterr().err


@pytest.mark.network
def test_log_of_the_native_logger(tmp_path):
    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    path = tmp_path / "native.lcmlog"
    logger = subprocess.Popen([str(native_binary("lcm-logger")), "--quiet", f"--lcm-url={url}",
                               str(path)])
    try:
        bus = lcm.LCM(url)
        wait_until_logging(bus, path)
        publish_at(bus, rate_hz=200, ticks=100)
        wait_until_written(path)
    finally:
        logger.send_signal(signal.SIGINT)
        assert logger.wait(timeout=10) == 0
    summary = logs.summarize(path, decode=True)
    wam, hand = summary.channels["WAM_STATE"], summary.channels["HAND_STATE"]
    assert (wam.count, wam.type_name, wam.decode_failures) == (100, "wam_state_t", 0)
    assert (hand.count, hand.type_name, hand.decode_failures) == (20, "hand_state_t", 0)
    assert wam.rate_hz == pytest.approx(200, rel=0.2)
    assert hand.rate_hz == pytest.approx(40, rel=0.2)
    assert not summary.ended_early


def wait_until_logging(bus, path, timeout_s=5.0):
    """Publishes probes until the logger has written one: it is then subscribed."""
    deadline = time.monotonic() + timeout_s
    while not (path.exists() and path.stat().st_size > 0):
        assert time.monotonic() < deadline, "lcm-logger wrote nothing"
        bus.publish("PROBE", b"probe")
        time.sleep(0.02)


def wait_until_written(path, quiet_s=0.1, timeout_s=2.0):
    """Until the log has stopped growing: what is in flight reaches the file before the logger stops."""
    deadline = time.monotonic() + timeout_s
    size = -1
    while path.stat().st_size != size and time.monotonic() < deadline:
        size = path.stat().st_size
        time.sleep(quiet_s)


def publish_at(bus, rate_hz, ticks):
    """WAM_STATE on every tick and HAND_STATE on every fifth, on an absolute schedule (no drift)."""
    start = time.monotonic()
    for tick in range(ticks):
        time.sleep(max(0.0, start + tick / rate_hz - time.monotonic()))
        bus.publish("WAM_STATE", msgs.wam_state_t().encode())
        if tick % 5 == 0:
            bus.publish("HAND_STATE", msgs.hand_state_t().encode())
