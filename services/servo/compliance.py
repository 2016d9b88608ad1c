"""Compliance from the wrist F/T: the reference yields to unwanted end-effector forces.

The offset q_e = K J^T F_e is added to the integrated joint reference at every step (as a joint
velocity, so that the joint limits apply to it too), so the
integral term lets go of the push instead of building up against it. F_e is the contact force
beyond the profile's reference force, outside its deadband, in the world frame, taken at the grasp
frame (the F/T torques are not used: the profiles give force thresholds only). K J^T F_e turns a
joint torque into a joint speed, the role 1 / P plays in a velocity loop; it is one gain for all
joints so that the yield is along J^T F_e.
"""

import functools

import numpy as np

from ait.model_library import load_object
from ait.model_library.objects import ComplianceProfile, object_types
from services.servo.task_space import length


def world_force(sensor_force: np.ndarray, flange_rotation: np.ndarray) -> np.ndarray:
    """The sensor's force (flange axes) in the world frame."""
    return flange_rotation @ sensor_force


def unwanted_force(force_world: np.ndarray, profile: ComplianceProfile) -> np.ndarray:
    """The force beyond the profile's reference, shortened by the deadband (zero inside it), so
    that the yield starts smoothly at the deadband's edge."""
    excess = force_world - np.asarray(profile.reference_force_n)
    norm = length(excess)
    return excess * (1.0 - profile.deadband_n / norm) if norm > profile.deadband_n else np.zeros(3)


def yield_velocity(jac_linear: np.ndarray, force: np.ndarray, gain_rad_s_per_n_m: float) -> np.ndarray:
    """K J^T F_e (7,) rad/s: integrated into the reference, the offset q_e per unit time."""
    return gain_rad_s_per_n_m * (jac_linear.T @ force)


class UnknownProfile(KeyError):
    """A target named a compliance profile that the model library does not have."""


def find_profile(name: str) -> ComplianceProfile:
    """The profile "TYPE/TASK" (e.g. "glass/grasp"), or for a bare "TASK" the most cautious (smallest
    deadband) of the library's profiles of that task: the target may not say which object it holds."""
    type_name, _, task = name.rpartition("/")
    candidates = _profiles_by_task().get(task, ())
    if type_name:
        candidates = [profile for owner, profile in candidates if owner == type_name]
    else:
        candidates = [profile for _, profile in candidates]
    if not candidates:
        raise UnknownProfile(f"no compliance profile {name!r} in the model library")
    return min(candidates, key=lambda profile: profile.deadband_n)


@functools.cache
def _profiles_by_task() -> dict[str, list[tuple[str, ComplianceProfile]]]:
    found: dict[str, list[tuple[str, ComplianceProfile]]] = {}
    for type_name in object_types():
        for profile in load_object(type_name).compliance:
            found.setdefault(profile.task, []).append((type_name, profile))
    return found
