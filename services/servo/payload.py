"""The held object as payload.

The wrist F/T is tared with the hand alone, so an object in the hand reads as its weight. The weight
read when the hand closes on an object is compensated in the gravity torques (a point mass at the
grasp frame, as the model has it) and taken out of the force that the compliance yields to, so that
a held object does not make the arm sink through the deadband; it is dropped when the hand lets go.
It is read once, at the grasp: a later push on the held object is a contact to yield to, not payload.
"""

import numpy as np

from ait import msgs
from ait.robot.grip import fingers_touching
from ait.robot.kinematics import STANDARD_GRAVITY_M_S2


class Payload:
    """The held object's mass, read from the F/T's world-frame force when a grasp begins; 0 when nothing is held."""

    def __init__(self, contact_n: float, grip_fingers: int, max_kg: float):
        self.contact_n = contact_n
        self.grip_fingers = grip_fingers
        self.max_kg = max_kg  # a push misread as weight must not make the gravity compensation lift the arm
        self.holding = False
        self.mass_kg = 0.0

    def update(self, hand: msgs.hand_state_t, force_world_n: np.ndarray) -> None:
        """On every HAND_STATE, with the F/T's force (N, world frame) at that time."""
        holding = fingers_touching(hand, self.contact_n) >= self.grip_fingers
        if holding and not self.holding:
            self.mass_kg = min(max(-float(force_world_n[2]) / STANDARD_GRAVITY_M_S2, 0.0), self.max_kg)
        elif not holding:
            self.mass_kg = 0.0
        self.holding = holding

    @property
    def weight_n(self) -> np.ndarray:
        """(3,) N, world frame: the force that the payload puts on the F/T."""
        return np.array([0.0, 0.0, -self.mass_kg * STANDARD_GRAVITY_M_S2])
