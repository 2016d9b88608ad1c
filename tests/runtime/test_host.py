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


class ArmWatcher(Service):
    """Keeps the utime of each WAM_STATE it is handed."""

    name = "arm_watcher"
    inputs = (Input("WAM_STATE", "on_state"),)

    def start(self, now):
        self.taken = []

    def on_state(self, msg, now):
        self.taken.append(msg.utime)


def arm_state(utime: int, publisher: str, publisher_id: int) -> bytes:
    state = msgs.wam_state_t()
    state.utime, state.publisher, state.publisher_id = utime, publisher, publisher_id
    return state.encode()


def test_a_hardware_stream_is_taken_from_one_publisher_and_from_another_once_it_fell_silent():
    host = ServiceHost(ArmWatcher, ArmWatcher.Params(), publish_bytes=lambda channel, data: None,
                       rng=np.random.default_rng(0), pid=0, measure_wall_time=False)
    host.start(0)
    ms = 1000
    host.deliver("WAM_STATE", arm_state(0, "emulator", 7), 0)
    host.deliver("WAM_STATE", arm_state(1, "emulator", 8), 2 * ms)  # restarted, while the first still runs
    host.deliver("WAM_STATE", arm_state(2, "intruder", 7), 4 * ms)
    host.deliver("WAM_STATE", arm_state(3, "emulator", 7), 50 * ms)  # 50 ms after its last: still its own
    host.deliver("WAM_STATE", arm_state(4, "intruder", 7), 100 * ms)  # 50 ms of silence: not yet another's
    host.deliver("WAM_STATE", arm_state(5, "emulator", 8), 100 * ms + 1)  # more than 50 ms: the new start's
    host.deliver("WAM_STATE", arm_state(6, "emulator", 7), 102 * ms)
    assert host.service.taken == [0, 3, 5]
    assert dict(host.rejects) == {("WAM_STATE", "second publisher"): 4}
    beats = []
    host._publish_bytes = lambda channel, data: beats.append(msgs.heartbeat_t.decode(data))
    host.heartbeat(1_000_000)
    host.heartbeat(2_000_000)
    assert [(b.state, b.detail) for b in beats] == [
        (msgs.heartbeat_t.STATE_DEGRADED, "a second publisher on WAM_STATE: 4 refused since the last heartbeat"),
        (msgs.heartbeat_t.STATE_RUNNING, "")]
    assert (beats[0].publisher, beats[0].publisher_id) == ("arm_watcher", 0), "it says who it is"


def test_what_a_service_publishes_carries_its_name_and_start():
    with Lockstep(seed=3) as sim, Lockstep(seed=3) as again, Lockstep(seed=4) as other:
        for rig in (sim, again, other):
            rig.add(Ponger)
        sent = []
        sim.tap("SERVO_TARGET", lambda channel, data, now: sent.append(msgs.servo_target_t.decode(data)))
        sim.start()
        sim.publish("USER_COMMAND", user_command(sim.now))
        ids = {rig.hosts[0].start_id for rig in (sim, again, other)}
    assert [(m.publisher, m.publisher_id) for m in sent] == [("ponger", sim.hosts[0].start_id)]
    assert len(ids) == 2, "the same start for the same seed, another for another"
