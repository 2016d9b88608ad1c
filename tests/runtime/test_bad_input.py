"""Bad input never stops a service: 10,000 malformed payloads interleaved with valid messages."""

import numpy as np

from ait import msgs
from ait.runtime import Lockstep
from ait.runtime.codecs import codec
from tests.fixtures.services import StrictReceiver, user_command


def _bins(index: int, counts: np.ndarray, counts_size: int | None = None) -> msgs.neural_bins_t:
    bins = msgs.neural_bins_t()
    bins.bin_index = index
    bins.bin_width_us = 30000
    bins.num_channels = len(counts)
    bins.counts = counts.astype("<i2").tobytes()
    bins.counts_size = len(bins.counts) if counts_size is None else counts_size
    return bins


def _malformed(kind: int, rng: np.random.Generator) -> tuple[str, bytes, tuple[str, str]]:
    """One bad payload and the (channel, reason) it must be counted under."""
    good = user_command(0, vx=0.1).encode()
    if kind == 0:
        return "USER_COMMAND", rng.bytes(int(rng.integers(0, 64))), ("USER_COMMAND", "wrong fingerprint")
    if kind == 1:
        return "USER_COMMAND", good[:int(rng.integers(8, len(good) - 1))], ("USER_COMMAND", "truncated or malformed")
    if kind == 2:
        cmd = user_command(0)
        cmd.velocity = (0.0, float("nan"), 0.0)
        return "USER_COMMAND", cmd.encode(), ("USER_COMMAND", "non-finite velocity")
    if kind == 3:
        cmd = user_command(0, vx=50.0)
        return "USER_COMMAND", cmd.encode(), ("USER_COMMAND", "velocity too large")
    if kind == 4:
        payload = _bins(0, np.ones(192), counts_size=2 * 192 - 2)
        payload.counts = payload.counts[:-2]
        return "NEURAL_BINS", payload.encode(), ("NEURAL_BINS", "counts_size does not match num_channels")
    counts = np.ones(192)
    counts[int(rng.integers(192))] = -3
    return "NEURAL_BINS", _bins(0, counts).encode(), ("NEURAL_BINS", "negative counts")


def test_malformed_payloads_are_dropped_and_counted_exactly_and_valid_ones_all_handled():
    rng = np.random.default_rng(3)
    expected_rejects: dict[tuple[str, str], int] = {}
    valid_commands = valid_bins = 0
    with Lockstep() as sim:
        receiver = sim.add(StrictReceiver)
        sim.start()
        for i in range(10_000):
            channel, payload, key = _malformed(i % 6, rng)
            sim.publish(channel, payload)
            expected_rejects[key] = expected_rejects.get(key, 0) + 1
            if i % 10 == 0:
                sim.publish("USER_COMMAND", user_command(i, vx=0.01, source=f"valid {i}"))
                sim.publish("NEURAL_BINS", _bins(i, np.full(192, i % 7)))
                valid_commands += 1
                valid_bins += 1
        sim.publish("USER_COMMAND", user_command(1, source="raise"))
        sim.run_for(0.01)
        host = sim.hosts[0]
        assert dict(host.rejects) == expected_rejects
        assert host.received == 10_000 + valid_commands + valid_bins + 1
        assert host.handler_errors == 1
    assert [c.source for c in receiver.commands] == [f"valid {i}" for i in range(0, 10_000, 10)]
    assert [b.bin_index for b in receiver.bins] == list(range(0, 10_000, 10))


def test_the_heartbeat_reports_rejects_by_reason_and_handler_errors():
    beats = []
    with Lockstep() as sim:
        sim.add(StrictReceiver)
        sim.tap("HEARTBEAT", lambda channel, data, now: beats.append(msgs.heartbeat_t.decode(data)))
        sim.start()
        for _ in range(3):
            sim.publish("USER_COMMAND", b"not an lcm message")
        sim.publish("USER_COMMAND", user_command(1, source="raise"))
        sim.run_for(1.5)
    at_start, one_second_later, at_close = beats
    assert [(r.channel, r.reason, r.count) for r in at_start.rejects] == [("USER_COMMAND", "wrong fingerprint", 3)]
    assert at_start.handler_errors == 1
    assert at_start.state == msgs.heartbeat_t.STATE_DEGRADED
    assert "1 handler errors" in at_start.detail
    # degraded only while errors keep coming; the counts stay
    assert one_second_later.state == msgs.heartbeat_t.STATE_RUNNING
    assert one_second_later.handler_errors == 1
    assert at_close.state == msgs.heartbeat_t.STATE_STOPPING
    assert not any(name.endswith("_ms_p99") for name in one_second_later.metric_names), \
        "handler compute times are wall time, left out of lockstep"


def test_reject_logging_is_throttled_to_one_line_per_channel_and_reason_per_second(caplog):
    with Lockstep() as sim:
        sim.add(StrictReceiver)
        sim.start()
        for _ in range(500):
            sim.publish("USER_COMMAND", b"junk")
        sim.run_for(1.5)
        for _ in range(500):
            sim.publish("USER_COMMAND", b"junk")
    lines = [r.getMessage() for r in caplog.records if "dropped" in r.getMessage()]
    assert len(lines) == 2
    assert "499 more since the last report" in lines[1]


def test_a_payload_is_whole_only_when_it_ends_exactly_where_its_encoding_does():
    decode = codec(msgs.user_command_t).decode
    whole = user_command(7, vx=0.1, source="decoder").encode()
    assert decode(whole).source == "decoder"
    assert decode(whole[:-1]) is None  # cut inside the last string
    assert decode(whole[:-8]) is None
    assert decode(whole + b"\0") is None  # trailing bytes
    assert decode(whole[:20]) is None  # cut inside a fixed field
