"""Finite but absurd messages on every input of the arm's loop, while the servo drives the arm: they
are refused and counted, and change nothing (lockstep, the real emulator)."""

import numpy as np

from ait import msgs
from services.emulator.safety import ACTIVE
from tests.services.servo.conftest import Target, grasp, target

HUGE = 1e308


def absurd_messages(rng: np.random.Generator) -> list[tuple[str, object]]:
    """One of each kind, with the absurd value at a random place."""
    joint, axis = int(rng.integers(7)), int(rng.integers(3))
    state = msgs.wam_state_t()
    state.position[joint] = HUGE * rng.choice((-1, 1))
    state.safety = msgs.wam_state_t.SAFETY_ACTIVE
    fast = msgs.wam_state_t()
    fast.velocity[joint] = 1e6
    command = msgs.wam_command_t()
    command.torque[joint] = 1e12
    ft = msgs.wam_ft_t()
    ft.force[axis] = -1e9
    spoofed = msgs.heartbeat_t()
    spoofed.name, spoofed.state = "../../etc/passwd", msgs.heartbeat_t.STATE_RUNNING
    storm = target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.0, 0.0, 1e12))
    storm.compliance_profile = "x" * 5000
    return [("WAM_STATE", state), ("WAM_STATE", fast), ("WAM_COMMAND", command), ("WAM_FT", ft),
            ("HEARTBEAT", spoofed), ("SERVO_TARGET", storm)]


def test_absurd_messages_on_every_input_are_refused_and_the_arm_holds_its_course(servo_rig):
    rig = servo_rig()
    rng = np.random.default_rng(18)
    moving = target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.0, 0.05, 0.0))
    rig.drive(lambda t: target(), 0.3)
    start = grasp(rig.last())[:3, 3]
    sent = 0
    for _ in range(150):  # 3 s: six absurd messages every 20 ms, beside the real targets
        for channel, msg in absurd_messages(rng):
            rig.sim.publish(channel, msg)
            sent += 1
        rig.drive(lambda t: moving, 0.02)
    hosts = {host.service.name: host for host in rig.sim.hosts}
    refused = sum(sum(hosts[name].rejects.values()) for name in ("emulator", "servo"))
    assert refused >= sent - 150, f"{refused} refused of {sent} (the heartbeats reach no service here)"
    assert all(host.handler_errors == 0 for host in hosts.values())
    assert all(state.safety == ACTIVE for state in rig.states[150:]), "no fault"
    assert rig.servo.ctx.metrics["nonfinite_torques"] == 0 and rig.servo.ctx.metrics["state_gaps"] == 0
    moved = grasp(rig.last())[:3, 3] - start
    np.testing.assert_allclose(moved, [0.0, 0.15, 0.0], atol=0.01)  # 3 s at 5 cm/s, as commanded
