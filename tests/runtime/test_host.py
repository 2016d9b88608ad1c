"""What a service publishes is checked as it goes out: the channel must be one of its outputs, the
message of the channel's type and valid; only then is it encoded, sent and counted."""

import numpy as np
import pytest

from ait import msgs
from ait.runtime import Input, Lockstep, Service
from ait.runtime.host import ServiceHost
from ait.validation import InvalidMessage
from tests.fixtures.services import Ponger, user_command


def test_only_a_valid_message_of_a_declared_output_s_type_is_sent():
    sent = []
    with Lockstep() as sim:
        sim.add(Ponger)
        sim.tap("SERVO_TARGET|TASK", lambda channel, data, now: sent.append((channel, data)))
        sim.start()
        host = sim.hosts[0]
        target = msgs.servo_target_t()
        with pytest.raises(ValueError, match="does not declare"):
            host.publish("TASK", msgs.task_t())
        with pytest.raises(TypeError, match="SERVO_TARGET carries servo_target_t, not user_command_t"):
            host.publish("SERVO_TARGET", user_command(0))
        target.squeeze = 2.0
        with pytest.raises(InvalidMessage, match="squeeze out of range"):
            host.publish("SERVO_TARGET", target)
        assert host.published == 0 and sent == []
        target.squeeze = 0.5
        host.ctx.publish("SERVO_TARGET", target)
        assert host.published == 1
    assert sent == [("SERVO_TARGET", target.encode())]


class Taker(Service):
    """Keeps what it is handed of USER_COMMAND and TASK."""

    name = "taker"
    inputs = (Input("USER_COMMAND", "on_message"), Input("TASK", "on_message"))

    def start(self, now):
        self.taken = []

    def on_message(self, msg, now):
        self.taken.append(msg.utime)


def taker(utime_window_us):
    host = ServiceHost(Taker, Taker.Params(), publish_bytes=lambda channel, data: None,
                       rng=np.random.default_rng(0), pid=0, measure_wall_time=False, utime_window_us=utime_window_us)
    host.start(0)
    return host


def test_a_real_time_host_refuses_a_message_stamped_far_from_its_clock_but_not_a_repeated_task():
    now = 10_000_000
    host = taker(utime_window_us=2_000_000)
    for utime in (now, now - 2_000_000, now + 2_000_000, now - 2_000_001, now + 2_000_001, 0):
        host.deliver("USER_COMMAND", user_command(utime).encode(), now)
    task = msgs.task_t()
    task.utime = now - 60_000_000  # the instruction in force, sent again with its own utime
    host.deliver("TASK", task.encode(), now)
    assert host.service.taken == [now, now - 2_000_000, now + 2_000_000, task.utime]
    assert dict(host.rejects) == {("USER_COMMAND", "utime far from the clock"): 3}


def test_without_a_window_every_utime_is_taken():
    host = taker(utime_window_us=None)  # lockstep: one virtual clock; a replay: the log's
    host.deliver("USER_COMMAND", user_command(0).encode(), 10_000_000)
    assert host.service.taken == [0] and not host.rejects
