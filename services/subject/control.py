"""The subject's intended velocity: a feedback controller on the delayed view, with motor noise.

Human BCI users are well modelled as a controller on a delayed (about 200 ms) estimate of the
effector (Willett et al. 2017, 2019; FACTS.md): u = f_target(distance) unit(goal - p) +
f_vel(speed) unit(v). Here f_target is proportional with a speed ceiling (a reach slows as it
nears the goal, like a minimum-jerk one, and has a top speed) and f_vel a negative gain on the
seen velocity (people brake when they see the arm move fast). Acting on a view 200 ms old, through
a decoder that smooths over another 450 ms, such a loop overshoots and hovers round the goal.

The noise is of two kinds that human motor commands show: signal-dependent (its size grows with
the command, Harris and Wolpert 1998), and slow wandering of aim and timing
(:class:`ait.bci.intention.IntentionNoise`).
"""

from dataclasses import dataclass

import numpy as np

from ait.bci.encoding import VELOCITY_SCALE, normalise_velocity
from ait.bci.intention import IntentionNoise


@dataclass(frozen=True)
class ControlLaw:
    gain_per_s: float = 2.5  # f_target: m/s of intended speed per m from the goal (1 / time constant)
    max_speed_m_s: float = 0.15  # f_target's ceiling: a brisk BCI reach (|u| = 1)
    damping: float = 0.3  # f_vel: share of the seen velocity intended against it
    grasp_gain: float = 4.0  # grasp velocity (-1..1) per unit of aperture error


def intended_velocity(law: ControlLaw, goal_m: np.ndarray | None, goal_aperture: float | None,
                      seen_m: np.ndarray, seen_velocity_m_s: np.ndarray, seen_aperture: float) -> np.ndarray:
    """(4,) intention: end-effector velocity (m/s, world) and grasp velocity (> 0 closes), toward
    a goal; without a goal position no translation is intended, without a goal aperture no grasp."""
    translation = np.zeros(3)
    if goal_m is not None:
        error_m = np.asarray(goal_m, dtype=float) - seen_m
        distance_m = float(np.linalg.norm(error_m))
        if distance_m > 0:
            translation = min(law.gain_per_s * distance_m, law.max_speed_m_s) / distance_m * error_m
        translation = translation - law.damping * np.asarray(seen_velocity_m_s, dtype=float)
    grasp = 0.0 if goal_aperture is None else float(np.clip(law.grasp_gain * (goal_aperture - seen_aperture),
                                                            -1.0, 1.0))
    return np.append(translation, grasp)


class MotorNoise:
    """Adds signal-dependent and slow noise to an intention (m/s and grasp units).

    Both are in the normalised units of the tuning model (|u| = 1 at 0.15 m/s): the
    signal-dependent part has a standard deviation of ``signal_fraction`` x |u| on each axis.
    """

    def __init__(self, signal_fraction: float, slow_std: float, slow_time_constant_s: float, bin_s: float,
                 rng: np.random.Generator):
        self.signal_fraction = signal_fraction
        self._slow = IntentionNoise(slow_std, slow_time_constant_s, bin_s, rng)
        self._rng = rng

    def __call__(self, intention: np.ndarray) -> np.ndarray:
        size = np.linalg.norm(normalise_velocity(intention))
        signal = self.signal_fraction * size * self._rng.standard_normal(intention.shape) * VELOCITY_SCALE
        return intention + signal + self._slow.next()
