"""The BarrettHand BH8-282's motors and TorqueSwitch clutches, as joint drives for the physics.

Each finger has one motor. Through the TorqueSwitch it turns the inner link and, geared at about
1/3, the outer link. When the inner link meets an object hard enough, the clutch slips: the inner
link stops where it is and the motor keeps closing the outer link alone, wrapping the finger around
the object. Opening the finger re-engages the clutch. The spread motor turns F1 and F2 together,
symmetrically. Joints are not backdrivable: an idle motor holds its position.

This module decides, from the commands and the measured joint angles, what each joint's drive
should be; the emulator applies the drives to the physics. It knows nothing about PyBullet.
"""

from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

import numpy as np

from ait import msgs

MODE_IDLE = msgs.hand_command_t.MODE_IDLE
MODE_VELOCITY = msgs.hand_command_t.MODE_VELOCITY
MODE_POSITION = msgs.hand_command_t.MODE_POSITION
FINGERS = 3
SPREAD = 3  # motor index of the spread in HAND_COMMAND


class Drive(Enum):
    VELOCITY = "velocity"
    POSITION = "position"


class JointDrive(NamedTuple):  # a tuple: eight are made every 500 Hz step
    """One joint's motor for the next step: a target (rad or rad/s) and the most torque it may use."""

    kind: Drive
    target: float
    max_torque_nm: float


@dataclass(frozen=True)
class HandParams:
    inner_max_rad: float = 2.443
    outer_max_rad: float = 0.838
    spread_max_rad: float = np.pi
    coupling: float = 1.0 / 3.0  # outer / inner while the clutch holds
    finger_speed_rad_s: float = 2.4  # inner link, full speed (open to closed in about 1 s)
    spread_speed_rad_s: float = 1.6
    finger_torque_nm: float = 1.2  # inner-link motor torque at full effort
    spread_torque_nm: float = 2.0
    breakaway_fraction: float = 0.5  # the clutch slips at this fraction of the motor's full torque
    # (below that effort the motor stalls before the clutch slips, and the finger does not wrap)
    position_gain_1_s: float = 10.0  # position mode: speed = gain x error, capped at full speed
    hold_torque_nm: float = 5.0  # what a non-backdrivable joint resists before it gives


class FingerReading(NamedTuple):
    inner_rad: float
    outer_rad: float
    inner_load_nm: float  # torque the inner joint's motor is applying (its reaction to contact)


def hand_params(hand) -> HandParams:
    """The motors' ranges, speeds and torques from the robot description (``RobotDescription.hand``);
    the clutch and the position loop keep the emulator's own figures."""
    return HandParams(inner_max_rad=hand.inner.upper_rad, outer_max_rad=hand.outer.upper_rad,
                      spread_max_rad=hand.spread.upper_rad, coupling=hand.outer_per_inner,
                      finger_speed_rad_s=hand.inner.velocity_rad_s, spread_speed_rad_s=hand.spread.velocity_rad_s,
                      finger_torque_nm=hand.inner.effort_n_m, spread_torque_nm=hand.spread.effort_n_m)


class BarrettHand:
    """Commands in, joint drives out; keeps the breakaway state of each finger."""

    def __init__(self, params: HandParams = HandParams()):
        self.params = params
        self.modes = [MODE_IDLE] * 4
        self.values = [0.0] * 4
        self.efforts = [1.0] * 4
        self.breakaway = [False] * FINGERS

    def command(self, modes, values, efforts) -> None:
        self.modes, self.values, self.efforts = list(modes), list(values), list(efforts)

    def finger_drives(self, finger: int, reading: FingerReading) -> tuple[JointDrive, JointDrive]:
        """(inner, outer) drives of one finger."""
        p = self.params
        speed = self._motor_speed(finger, reading.inner_rad, p.finger_speed_rad_s)
        torque = self.efforts[finger] * p.finger_torque_nm
        if speed > 0 and reading.inner_load_nm >= p.breakaway_fraction * p.finger_torque_nm:
            self.breakaway[finger] = True
        elif speed < 0:
            self.breakaway[finger] = False
        coupled = JointDrive(Drive.POSITION, min(reading.inner_rad * p.coupling, p.outer_max_rad), p.hold_torque_nm)
        if self.breakaway[finger]:
            # the clutch slipped: the motor's travel goes to the outer link, and the inner link stays
            # pressed on the object with the torque the slipping clutch still passes on
            inner = JointDrive(Drive.VELOCITY, speed, p.breakaway_fraction * p.finger_torque_nm)
            outer_speed = speed * p.coupling if reading.outer_rad < p.outer_max_rad else 0.0
            return inner, JointDrive(Drive.VELOCITY, outer_speed, torque)
        if speed == 0.0:
            return JointDrive(Drive.VELOCITY, 0.0, p.hold_torque_nm), coupled
        return JointDrive(Drive.VELOCITY, speed, torque), coupled

    def spread_drive(self, spread_rad: float) -> JointDrive:
        """The drive of both spread joints (F1 and F2 turn together)."""
        p = self.params
        speed = self._motor_speed(SPREAD, spread_rad, p.spread_speed_rad_s)
        if speed == 0.0:
            return JointDrive(Drive.VELOCITY, 0.0, p.hold_torque_nm)
        return JointDrive(Drive.VELOCITY, speed, self.efforts[SPREAD] * p.spread_torque_nm)

    def _motor_speed(self, motor: int, angle: float, full_speed: float) -> float:
        """Signed speed of a motor's link; 0 at a limit it is pushing against."""
        mode, value = self.modes[motor], self.values[motor]
        high = self.params.spread_max_rad if motor == SPREAD else self.params.inner_max_rad
        if mode == MODE_VELOCITY:
            speed = _clip(value, full_speed)
        elif mode == MODE_POSITION:
            speed = _clip(self.params.position_gain_1_s * (value - angle), full_speed)
        else:
            return 0.0
        if (speed > 0 and angle >= high) or (speed < 0 and angle <= 0.0):
            return 0.0
        return speed


def _clip(value: float, limit: float) -> float:
    """``value`` within +-``limit``: np.clip's result, without its cost on one number."""
    return float(min(max(value, -limit), limit))
