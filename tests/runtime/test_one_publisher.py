"""One publisher per hardware stream, on the real emulator and servo in real time: a second
publisher of WAM_STATE or SERVO_TARGET is refused, the servo says so in its next heartbeat and the
monitor raises it, and the arm goes on under the emulator's stream."""

import time

import lcm
import pytest

from ait import msgs
from tests.fixtures.bus import Heartbeats, private_url, start_service, stop

pytestmark = pytest.mark.network
REPORTED_WITHIN_S = 1.0  # issue 18: rejected and reported within 1 s


def second_publishers(beat: msgs.heartbeat_t | None) -> dict[str, int]:
    return {r.channel: r.count for r in beat.rejects if r.reason == "second publisher"} if beat else {}


def test_a_second_publisher_of_the_arm_s_state_or_of_targets_is_refused_and_reported_within_a_second():
    url = private_url()
    heartbeats = Heartbeats(url)
    services = [start_service(name, url) for name in ("emulator", "servo", "monitor")]
    lc = lcm.LCM(url)
    states: list[msgs.wam_state_t] = []
    lc.subscribe("ARM_STATE", lambda channel, data: states.append(msgs.wam_state_t.decode(data)))

    def listen(seconds: float) -> None:
        heartbeats.wait_for(lambda beats: False, seconds)
        while lc.handle_timeout(0) > 0:
            pass
    try:
        assert heartbeats.wait_for(lambda beats: {"emulator", "servo", "monitor"} <= beats.keys(), 60.0), "all up"
        target = msgs.servo_target_t()  # hold still, from the assist; then another "assist" of another start
        target.publisher, target.publisher_id = "assist", 1
        spoof = msgs.wam_state_t()  # a second arm, at rest somewhere else
        spoof.publisher, spoof.publisher_id = "emulator", 99
        spoof.position, spoof.velocity, spoof.torque = [0.3] * 7, [0.0] * 7, [0.0] * 7
        both = {"WAM_STATE", "SERVO_TARGET"}
        spoofed_at = reported_at = None
        raised = False  # by the monitor
        for index in range(200):  # 2 s at 100 Hz, the second publishers from the 51st on
            target.utime = target.cause_utime = spoof.utime = time.time_ns() // 1000
            if index >= 50:
                spoofed_at = spoofed_at or time.monotonic()
                target.publisher_id = 2 if index % 2 else 1
                lc.publish("WAM_STATE", spoof.encode())
            lc.publish("SERVO_TARGET", target.encode())
            listen(0.01)  # 10 ms, hearing the heartbeats and the arm meanwhile
            if reported_at is None and second_publishers(heartbeats.latest.get("servo")).keys() == both:
                reported_at = time.monotonic()
            raised = raised or "servo degraded: a second publisher on" in heartbeats.latest["monitor"].detail
        assert reported_at is not None and reported_at - spoofed_at <= REPORTED_WITHIN_S + 0.1
        for _ in range(25):  # a heartbeat after the last of them
            listen(0.05)
            raised = raised or "servo degraded: a second publisher on" in heartbeats.latest["monitor"].detail
        servo = heartbeats.latest["servo"]
        assert second_publishers(servo) == {"WAM_STATE": 150, "SERVO_TARGET": 75}
        assert raised, "the monitor raised it"
        assert states and all(s.safety == msgs.wam_state_t.SAFETY_ACTIVE for s in states[-20:]), \
            "the arm went on, under the servo"
        assert all(s.publisher == "emulator" and s.publisher_id != 99 for s in states)
    finally:
        codes = [stop(process) for process in services]
    assert codes == [0, 0, 0]
