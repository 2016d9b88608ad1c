"""A simple simulated subject for calibration: reach toward targets on a small sphere and grasp.

The ideal velocity points from the cursor to the target, capped at a peak speed and slowing on the
approach; the grasp aperture (0 open .. 1 closed) moves toward a target aperture likewise. The
subject's intention is that ideal velocity (scaled by engagement: watching the arm move in step 1
modulates less than controlling it) plus slow noise: people neither aim nor time perfectly.
"""

from dataclasses import dataclass

import numpy as np

from ait.bci.encoding import N_AXES, VELOCITY_SCALE


@dataclass(frozen=True)
class ReachTask:
    target_radius_m: float = 0.08  # "a few cm", the scale of the paper's ARAT reaches
    peak_speed_m_s: float = 0.15
    approach_time_constant_s: float = 0.4
    trial_s: float = 1.5
    intention_noise: float = 0.25  # std, normalised units (|u| = 1 at 0.15 m/s)
    intention_noise_time_constant_s: float = 0.5
    observation_engagement: float = 0.5  # step 1: watching modulates about half as much

    def start(self) -> np.ndarray:
        """The cursor state at the start of a trial: (x, y, z) m at the centre, aperture half open."""
        return np.array([0.0, 0.0, 0.0, 0.5])

    def random_target(self, rng: np.random.Generator) -> np.ndarray:
        direction = rng.standard_normal(3)
        return np.append(self.target_radius_m * direction / np.linalg.norm(direction), rng.integers(0, 2))

    def ideal_velocity(self, state: np.ndarray, target: np.ndarray) -> np.ndarray:
        """Toward the target at min(peak, distance / tau) in m/s; grasp likewise, within -1..1."""
        error = target - state
        distance_m = np.linalg.norm(error[:3])
        translation = error[:3] * min(1.0 / self.approach_time_constant_s,
                                      self.peak_speed_m_s / max(distance_m, 1e-12))
        grasp = np.clip(error[3] / self.approach_time_constant_s, -1.0, 1.0)
        return np.append(translation, grasp)

    def moved(self, state: np.ndarray, velocity: np.ndarray, dt_s: float) -> np.ndarray:
        state = state + velocity * dt_s
        state[3] = np.clip(state[3], 0.0, 1.0)
        return state


class IntentionNoise:
    """Slow (first-order low-pass) noise on the intended velocity, in m/s and grasp units: people
    neither aim nor time perfectly, and their errors wander rather than flicker.

    ``std`` is in normalised units (|u| = 1 at 0.15 m/s) and is the stationary standard deviation.
    """

    def __init__(self, std: float, time_constant_s: float, bin_s: float, rng: np.random.Generator):
        self._decay = np.exp(-bin_s / time_constant_s)
        self._drive = std * np.sqrt(1.0 - self._decay**2)
        self._rng = rng
        self._noise = std * rng.standard_normal(N_AXES)

    def next(self) -> np.ndarray:
        self._noise = self._decay * self._noise + self._drive * self._rng.standard_normal(N_AXES)
        return self._noise * VELOCITY_SCALE
