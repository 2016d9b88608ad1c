"""The servo and the emulator in lockstep, with a test playing the assist: targets every 20 ms."""

from collections.abc import Callable

import numpy as np
import pytest

from ait import msgs
from ait.robot.description import load_description
from ait.robot.kinematics import elbow_position, grasp_pose
from ait.runtime import Lockstep
from services.emulator import Emulator
from services.emulator.service import EmulatorParams
from services.servo import Servo
from services.servo.params import ServoParams
from tests.services.emulator.conftest import Rig

DESCRIPTION = load_description()
TARGET_PERIOD_S = 0.02
Target = msgs.servo_target_t


def target(translation=Target.TARGET_HOLD, rotation=Target.TARGET_HOLD, position=(0.0, 0.0, 0.0),
           orientation=(0.0, 0.0, 0.0, 1.0), linear_velocity=(0.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, 0.0),
           max_linear_speed=0.2, max_angular_speed=1.0, hand_mode=Target.HAND_KEEP, profile="free") -> Target:
    msg = Target()
    msg.translation_mode, msg.rotation_mode = translation, rotation
    msg.position, msg.orientation = list(position), list(orientation)
    msg.linear_velocity, msg.angular_velocity = list(linear_velocity), list(angular_velocity)
    msg.max_linear_speed, msg.max_angular_speed = max_linear_speed, max_angular_speed
    msg.hand_mode, msg.hand_preset = hand_mode, [0.0] * 4
    msg.compliance_profile = profile
    return msg


class ServoRig:
    """The emulator (neutral start), the servo and ``others`` ((class, params) pairs, for what sits
    upstream of the servo); ``drive`` plays targets, ``states`` are the WAM_STATEs received since
    start."""

    def __init__(self, servo: ServoParams, emulator: EmulatorParams, others=()):
        self.sim = Lockstep(seed=1)
        self.rig = Rig(self.sim, self.sim.add(Emulator, emulator))
        self.servo: Servo = self.sim.add(Servo, servo)
        self.others = [self.sim.add(cls, params) for cls, params in others]
        self.sim.tap("WAM_COMMAND", self.rig._keeper("WAM_COMMAND", msgs.wam_command_t))
        self.sim.start()

    @property
    def states(self) -> list[msgs.wam_state_t]:
        return self.rig.received["WAM_STATE"]

    def last(self, channel: str = "WAM_STATE"):
        return self.rig.last(channel)

    def drive(self, make_target: Callable[[float], Target], seconds: float) -> None:
        """Publishes ``make_target(t)`` every 20 ms for ``seconds`` (t from the start of the drive)."""
        start = self.sim.now
        for _ in range(round(seconds / TARGET_PERIOD_S)):
            msg = make_target((self.sim.now - start) / 1e6)
            msg.utime = msg.cause_utime = self.sim.now
            self.sim.publish("SERVO_TARGET", msg)
            self.sim.run_for(TARGET_PERIOD_S)


def joints(state: msgs.wam_state_t) -> np.ndarray:
    return np.array(state.position)


def grasp(state: msgs.wam_state_t) -> np.ndarray:
    return grasp_pose(DESCRIPTION, joints(state))


def elbow_height(state: msgs.wam_state_t) -> float:
    return float(elbow_position(DESCRIPTION, joints(state))[2])


@pytest.fixture
def servo_rig():
    """servo_rig(ServoParams(...), EmulatorParams(...)): the two in lockstep, closed after the test."""
    rigs = []

    def build(servo: ServoParams = ServoParams(), emulator: EmulatorParams = EmulatorParams(start_pose="neutral")):
        rigs.append(ServoRig(servo, emulator))
        return rigs[-1]

    yield build
    for rig in rigs:
        rig.sim.close()
