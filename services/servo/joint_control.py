"""Joint-velocity PI control to torques, on top of gravity compensation, with the torque that gives
the reference's acceleration fed forward, and stall detection.

The integral of the velocity error is the reference's lead over the measured position,
q_ref - q, since the reference is the integral of the commanded velocity (plus the compliance
offsets). So the integral torque is what builds up when something holds the arm back, which is
what the stall detection watches. There is no D term: it would act on the measured acceleration,
and the light wrist (its J5-J7 mode of ~3e-4 kg m^2) takes no more velocity feedback than it has.
So the wrist is soft: without the feedforward, the arm's deceleration at a stop swung the hand on it
for half a second (about 2 Hz); with it, each joint gets the torque its share of the motion needs.
"""

import copy
from dataclasses import dataclass

import numpy as np

from ait.compiled import V, compiled


@dataclass(frozen=True)
class JointLoop:
    velocity_gains: np.ndarray  # (7,) N m s/rad
    integral_gains: np.ndarray  # (7,) N m/rad
    pid_limits: np.ndarray  # (7,) N m, the controller's share
    motor_limits: np.ndarray  # (7,) N m, what the motors apply

    def integral_torques(self, reference_lead: np.ndarray) -> np.ndarray:
        return self.integral_gains * reference_lead

    def torques(self, qd_command: np.ndarray, qd: np.ndarray, reference_lead: np.ndarray,
                gravity: np.ndarray, feedforward: np.ndarray, scale: np.ndarray) -> np.ndarray:
        """Gravity compensation plus the controller's torque, the PI output and the ``feedforward``
        (M(q) times the reference's acceleration), times ``scale`` per joint: the controller's torque
        within the PID limits and the sum within the motor limits."""
        return _pi_torques(self.velocity_gains, self.integral_gains, self.pid_limits, self.motor_limits,
                           qd_command, qd, reference_lead, gravity, feedforward, scale)


@compiled(V(V, V, V, V, V, V, V, V, V, V))
def _pi_torques(velocity_gains, integral_gains, pid_limits, motor_limits, qd_command, qd, reference_lead, gravity,
                feedforward, scale):
    pi = scale * (velocity_gains * (qd_command - qd) + integral_gains * reference_lead + feedforward)
    pi = np.minimum(np.maximum(pi, -pid_limits), pid_limits)
    return np.minimum(np.maximum(gravity + pi, -motor_limits), motor_limits)


class StallDetector:
    """Ramps down the controller torque of joints whose integral torque built up past a threshold:
    they push against something that the wrist F/T cannot see (a contact above the wrist). A
    stalled joint recovers, its wound-up reference dropped, once it is commanded away from the
    stall; its torque then ramps up again."""

    def __init__(self, thresholds_n_m: np.ndarray, ramp_s: float, release_rad_s: float):
        self.thresholds = thresholds_n_m
        self.ramp_s = ramp_s
        self.release_rad_s = release_rad_s
        self.direction = np.zeros(len(thresholds_n_m))  # sign of the stalled push, 0: not stalled
        self.scale = np.ones(len(thresholds_n_m))  # of each joint's controller torque
        self.engaged = False  # a joint stalled, or its torque not yet back to full
        self._none = np.zeros(len(thresholds_n_m), dtype=bool)
        self._none.flags.writeable = False

    @property
    def stalled(self) -> np.ndarray:
        return self.direction != 0

    def copy(self) -> "StallDetector":
        """The detector as it is now, to go back to (``update`` changes ``direction`` in place)."""
        twin = copy.copy(self)
        twin.direction = self.direction.copy()
        return twin

    def update(self, integral_torques: np.ndarray, qd_desired: np.ndarray, dt: float) -> np.ndarray:
        """Called every control step; returns the joints that recovered in it (their references
        should be set back to the measured positions)."""
        if not self.engaged and max((np.abs(integral_torques) - self.thresholds).tolist()) <= 0.0:
            return self._none  # nothing stalls, as in almost every step: skip the work
        stalled = self.stalled
        recovered = stalled & (qd_desired * self.direction < -self.release_rad_s)
        self.direction[recovered] = 0
        newly = (~stalled | recovered) & (np.abs(integral_torques) > self.thresholds)  # free, or just freed
        self.direction[newly] = np.sign(integral_torques[newly])
        step = dt / self.ramp_s
        self.scale = (self.scale + np.where(self.stalled, -step, step)).clip(0.0, 1.0)
        self.engaged = bool(self.direction.any() or self.scale.min() < 1.0)
        return recovered
