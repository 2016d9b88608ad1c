"""The calibration's trials as plain functions: where the targets are and what the ideal motion is.

A block is centre-out-and-back: each out trial goes from the centre to a random target on a shell
around it, the next one back to the centre, so the arm never needs to be reset by hand and every
movement is a labelled one. The ideal velocity is the one :class:`ait.bci.intention.ReachTask`
defines for the cursor model (toward the target, capped, slowing on the approach), here on the
real hand; ortho-impedance works in the normalised velocity space of the tuning model, so that a
0.15 m/s translation and a full-speed grasp count alike in "off the ideal direction".
"""

from dataclasses import dataclass

import numpy as np

from ait.bci.calibration import ortho_impedance
from ait.bci.encoding import VELOCITY_SCALE, normalise_velocity
from ait.bci.intention import ReachTask


@dataclass(frozen=True)
class Trial:
    target_m: np.ndarray  # (3,) grasp-frame position, world
    aperture: float  # 0 open .. 1 closed, the hand's target
    out: bool  # to the shell (True) or back to the centre


def shell_target(centre_m: np.ndarray, min_radius_m: float, max_radius_m: float,
                 rng: np.random.Generator) -> np.ndarray:
    """A point in a random direction from ``centre_m`` at a distance uniform in the radii."""
    direction = rng.standard_normal(3)
    distance_m = rng.uniform(min_radius_m, max_radius_m)
    return np.asarray(centre_m, dtype=float) + distance_m * direction / np.linalg.norm(direction)


def out_and_back(centre_m: np.ndarray, n_targets: int, min_radius_m: float, max_radius_m: float,
                 rng: np.random.Generator, *, random_apertures: bool) -> list[Trial]:
    """2 x ``n_targets`` trials; with ``random_apertures`` the hand closes or opens on the way out
    (observation), else it opens (reaching: TASK carries no aperture, the subject keeps it open)."""
    trials = []
    for _ in range(n_targets):
        aperture = float(rng.integers(0, 2)) if random_apertures else 0.0
        trials.append(Trial(shell_target(centre_m, min_radius_m, max_radius_m, rng), aperture, out=True))
        trials.append(Trial(np.asarray(centre_m, dtype=float), 0.5 if random_apertures else 0.0, out=False))
    return trials


def ideal_velocity(task: ReachTask, hand_m: np.ndarray, aperture: float, trial: Trial) -> np.ndarray:
    """(4,) ideal velocity (m/s, grasp -1..1) from where the hand is toward the trial's target."""
    return task.ideal_velocity(np.append(hand_m, aperture), np.append(trial.target_m, trial.aperture))


def assisted(decoded: np.ndarray, ideal: np.ndarray, attenuation: float) -> np.ndarray:
    """The decoded (4,) command with ``attenuation`` of its part off the ideal direction removed,
    measured in normalised units."""
    return ortho_impedance(normalise_velocity(decoded), normalise_velocity(ideal), attenuation) * VELOCITY_SCALE


def arrived(hand_m: np.ndarray, aperture: float, trial: Trial, *, within_m: float, aperture_within: float) -> bool:
    """The hand within ``within_m`` of the target and its aperture within ``aperture_within``."""
    return bool(np.linalg.norm(trial.target_m - hand_m) < within_m and abs(trial.aperture - aperture) < aperture_within)
