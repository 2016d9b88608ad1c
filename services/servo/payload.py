"""The held object as payload.

The wrist F/T is tared with the hand alone, so an object in the hand reads as its weight. That weight
is compensated in the gravity torques (a point mass at the grasp frame, as the model has it) and
taken out of the force that the compliance yields to, so that a held object does not make the arm
sink through the deadband; it is dropped when the hand lets go.

When the hand closes, the table still carries the object: its weight comes onto the hand as it lifts
off. The payload is the most weight read since the grasp (smoothed over ``time_constant_s``, against
the sensor's noise), so it grows with the lift and stays while the object is carried. Read only at
the closing, a 0.65 kg cube was no payload at all: its 6.4 N passed the deadband, and the compliance
let the arm sink under it until the cube dragged on the table into the platform's side. A push up on
the held object (setting it down) reads as less weight and is yielded to, as a contact.
"""

import math

import numpy as np

from ait import msgs
from ait.robot.grip import fingers_touching
from ait.robot.kinematics import STANDARD_GRAVITY_M_S2


class Payload:
    """The held object's mass: the most (smoothed) weight the F/T read since the hand closed on it,
    from its world-frame force; 0 when nothing is held."""

    def __init__(self, contact_n: float, grip_fingers: int, max_kg: float, time_constant_s: float):
        self.contact_n = contact_n
        self.grip_fingers = grip_fingers
        self.max_kg = max_kg  # a push misread as weight must not make the gravity compensation lift the arm
        self.time_constant_s = time_constant_s
        self.holding = False
        self.mass_kg = 0.0
        self._smoothed_kg = 0.0
        self._last_utime: int | None = None

    def update(self, hand: msgs.hand_state_t, force_world_n: np.ndarray) -> None:
        """On every HAND_STATE, with the F/T's force (N, world frame) at that time."""
        holding = fingers_touching(hand, self.contact_n) >= self.grip_fingers
        reading = min(max(-float(force_world_n[2]) / STANDARD_GRAVITY_M_S2, 0.0), self.max_kg)
        if not holding:
            self.mass_kg = self._smoothed_kg = 0.0
        elif not self.holding:  # the grasp closed: the first reading, the table still under the object
            self.mass_kg = self._smoothed_kg = reading
        else:
            dt_s = max((hand.utime - self._last_utime) / 1e6, 0.0)
            self._smoothed_kg += (1.0 - math.exp(-dt_s / self.time_constant_s)) * (reading - self._smoothed_kg)
            self.mass_kg = max(self.mass_kg, self._smoothed_kg)
        self.holding, self._last_utime = holding, hand.utime

    @property
    def weight_n(self) -> np.ndarray:
        """(3,) N, world frame: the force that the payload puts on the F/T."""
        return np.array([0.0, 0.0, -self.mass_kg * STANDARD_GRAVITY_M_S2])
