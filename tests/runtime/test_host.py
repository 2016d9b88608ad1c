"""What a service publishes is checked as it goes out: the channel must be one of its outputs, the
message of the channel's type and valid; only then is it encoded, sent and counted."""

import pytest

from ait import msgs
from ait.runtime import Lockstep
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
