"""Where the subject judges the hand to be: seen from its seat, with the depth misjudged.

The subjects sat about 1 m to the left of the robot with a direct view of the table (FACTS.md).
From one viewpoint, how far the hand is along the line of sight is what people judge worst: a
hand level with an object to the side can be a few centimetres in front of or behind it. So the
subject sees the hand shifted along its line of sight by an error drawn afresh at every reach (each
attempt sizes up the gap anew) and steers the seen hand onto the object. Under direct control the
fingers then close off-centre, pushing the object or missing it, as the paper's subjects did; AIT's
assistance brings the hand to the grasp pose whatever the subject misjudged. A hand that stays put
is seen as such whatever its misjudged depth (:class:`Stillness`).
"""

import numpy as np


def misjudged(hand_m: np.ndarray, seat_m: np.ndarray, depth_error_m: float) -> np.ndarray:
    """Where the hand at ``hand_m`` seems to be from ``seat_m`` (the eyes), ``depth_error_m``
    farther along the line of sight (nearer if negative)."""
    line = np.asarray(hand_m, dtype=float) - np.asarray(seat_m, dtype=float)
    return hand_m + depth_error_m / np.linalg.norm(line) * line


class Stillness:
    """How long the hand has stayed within ``radius_m`` of where it came to rest: ``update`` with
    each view."""

    def __init__(self, radius_m: float):
        self.radius_m = radius_m
        self.rest_m: np.ndarray | None = None
        self.since_s = 0.0

    def update(self, hand_m: np.ndarray, now_s: float) -> float:
        if self.rest_m is None or np.linalg.norm(hand_m - self.rest_m) > self.radius_m:
            self.rest_m, self.since_s = np.array(hand_m, dtype=float), now_s
        return now_s - self.since_s
