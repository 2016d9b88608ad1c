"""Human-robot arbitration (the paper's "Human-Robot Arbitration"): D = (1 - alpha) A + alpha U.

alpha = 1 / (1 + exp(-a (1 - I) + o)) with I = 1 - t the confidence. The offset o is chosen so
that alpha reaches alpha_min exactly at full confidence (o = ln((1 - alpha_min) / alpha_min)), and
the slope a so that the user has (nearly) full control at the launch point; alpha is then kept in
[alpha_min, 1]. Positions blend linearly, orientations by slerp.

Break-away: when the user's command pushes against the assistance (its component against the
assistance's direction above a speed) for long enough, the user gets full control; they give it
back only after agreeing again for a while (hysteresis, so control does not chatter between the
two). The command is low-passed first: the decoder's noise is not a user's intent.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ait import quaternions
from ait.runtime.params import param
from services.assist.vectors import Vec3, dot


def alpha_offset(alpha_min: float) -> float:
    return math.log((1.0 - alpha_min) / alpha_min)


def arbitration_alpha(confidence: float, slope: float, alpha_min: float) -> float:
    """The user's share of control at intent confidence I (0 .. 1)."""
    alpha = 1.0 / (1.0 + math.exp(-slope * (1.0 - confidence) + alpha_offset(alpha_min)))
    return min(max(alpha, alpha_min), 1.0)


def slerp(q0: Sequence[float], q1: Sequence[float], fraction: float) -> np.ndarray:
    """The unit quaternion ``fraction`` of the way from q0 to q1 along the shorter arc."""
    q0, q1 = [float(v) for v in q0], [float(v) for v in q1]
    cos = quaternions.dot(q0, q1)
    if cos < 0.0:  # q and -q are one rotation: take the shorter way
        q1, cos = [-v for v in q1], -cos
    if cos > 1.0 - 1e-9:
        q = [a + fraction * (b - a) for a, b in zip(q0, q1)]
    else:
        angle = math.acos(cos)
        w0, w1, sin = math.sin((1.0 - fraction) * angle), math.sin(fraction * angle), math.sin(angle)
        q = [(w0 * a + w1 * b) / sin for a, b in zip(q0, q1)]
    norm = math.sqrt(quaternions.dot(q, q))
    return np.array([v / norm for v in q])


def blend(automated_m: Vec3, automated_xyzw: Sequence[float], user_m: Vec3, user_xyzw: Sequence[float],
          alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """D = (1 - alpha) A + alpha U: (position (3,), orientation xyzw (4,))."""
    position = np.array([(1.0 - alpha) * a + alpha * u for a, u in zip(automated_m, user_m)])
    return position, slerp(automated_xyzw, user_xyzw, alpha)


@dataclass(frozen=True)
class BreakAwayParams:
    oppose_m_s: float = param(0.08, "the user's velocity this fast against the assistance's direction disagrees")
    agree_cos: float = param(0.5, "the user's velocity this close (cosine) to the assistance's direction agrees again")
    min_speed_m_s: float = param(0.02, "slower commands agree with nothing")
    time_constant_s: float = param(0.3, "the user's velocity is low-passed: the decoder's noise is no intent")
    hold_s: float = param(0.5, "s of disagreement that give the user control")
    rejoin_s: float = param(1.0, "s of agreement that give it back")


class BreakAway:
    """Whether the user has broken away from the assistance, with hysteresis in direction and time,
    judged on the low-passed user velocity."""

    def __init__(self, params: BreakAwayParams = BreakAwayParams()):
        self.params = params
        self.broken = False
        self.velocity = (0.0, 0.0, 0.0)  # the user's, low-passed
        self._for_s = 0.0  # how long the command has pointed toward the other state

    def update(self, user_velocity: Vec3, assist_direction: Vec3, dt: float) -> bool:
        p = self.params
        decay = math.exp(-dt / p.time_constant_s)
        self.velocity = tuple(decay * v + (1.0 - decay) * float(u) for v, u in zip(self.velocity, user_velocity))
        reach = math.sqrt(dot(assist_direction, assist_direction))
        if reach == 0.0:
            return self.broken
        along = dot(self.velocity, assist_direction) / reach
        speed = math.sqrt(dot(self.velocity, self.velocity))
        leaving = (speed >= p.min_speed_m_s and along > p.agree_cos * speed) if self.broken else -along > p.oppose_m_s
        self._for_s = self._for_s + dt if leaving else 0.0
        if self._for_s >= (p.rejoin_s if self.broken else p.hold_s) - 1e-9:  # sums of dt round down
            self.broken, self._for_s = not self.broken, 0.0
        return self.broken

    def reset(self) -> None:
        self.broken, self.velocity, self._for_s = False, (0.0, 0.0, 0.0), 0.0
