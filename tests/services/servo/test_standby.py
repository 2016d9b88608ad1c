"""A standby servo beside the active one, in lockstep with the real emulator: it waits while the
active servo commands, and takes the arm as it moves when the active one goes silent."""

import numpy as np

from ait import msgs
from services.emulator.service import EmulatorParams
from services.servo import StandbyServo
from services.servo.params import ServoParams, StandbyServoParams
from tests.services.servo.conftest import ServoRig, Target, grasp, target

SPEED_M_S = 0.08
KILL_S = 0.6


def moving(t: float) -> Target:
    return target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.0, -SPEED_M_S, 0.0))


def silence(service) -> None:
    """The service dies, as far as the bus can tell: nothing it publishes goes out any more."""
    service.ctx.publish = lambda channel, msg: None


def hand_path(kill: bool) -> tuple[np.ndarray, ServoRig]:
    """The hand's positions every 20 ms over 1.4 s of a steady 8 cm/s move; with ``kill``, the
    active servo dies at 0.6 s."""
    rig = ServoRig(ServoParams(), EmulatorParams(start_pose="neutral"), others=[(StandbyServo, StandbyServoParams())])
    path = []
    for step in range(70):
        if kill and step == round(KILL_S / 0.02):
            silence(rig.servo)
        rig.drive(moving, 0.02)
        path.append(grasp(rig.last())[:3, 3])
    return np.array(path), rig


def test_the_standby_listens_while_the_active_servo_commands():
    _, rig = hand_path(kill=False)
    standby = rig.others[0]
    assert standby.ctx.metrics["takeovers"] == 0 and not standby.role.commanding
    assert rig.servo.role.commanding and rig.servo.ctx.metrics["takeovers"] == 1, "the primary took it at start"
    rig.sim.close()


def test_when_the_active_servo_dies_the_standby_takes_the_arm_as_it_moves():
    expected, calm = hand_path(kill=False)
    path, rig = hand_path(kill=True)
    standby = rig.others[0]
    assert standby.ctx.metrics["takeovers"] == 1 and standby.role.commanding
    assert {s.safety for s in rig.states} <= {msgs.wam_state_t.SAFETY_IDLE, msgs.wam_state_t.SAFETY_ACTIVE}, \
        "never faulted: taken well within the arm's 50 ms watchdog"
    after = round(KILL_S / 0.02)
    assert np.abs(path[:after] - expected[:after]).max() == 0.0, "the same run up to the kill"
    deviation = np.linalg.norm(path - expected, axis=1).max()
    assert deviation < 0.003, f"the hand kept on its course (off it by {deviation * 1e3:.1f} mm at most: 0.9 here)"
    assert path[-1][1] - path[after][1] < -0.8 * SPEED_M_S * (1.4 - KILL_S), "still moving as told"
    start_us = rig.states[0].utime
    commands = np.array([c.torque for c in rig.rig.received["WAM_COMMAND"] if c.utime > start_us + KILL_S * 1e6])
    assert np.abs(np.diff(commands, axis=0)).max() < 1.5, \
        "no jump in torque at the takeover beyond a new command's (1.1 N m here, 0.9 at the start of the move: " \
        "the inertial feedforward as the reference's velocity goes from the arm's to the servo's)"
    calm.sim.close()
    rig.sim.close()
