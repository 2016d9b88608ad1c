"""Limits that hold whatever the target asks: the workspace box, joint positions, speeds and
accelerations. The position limits brake at a deceleration the acceleration limit allows, so that
the acceleration limit, applied last, never carries the reference past them. Compiled
(:mod:`ait.compiled`), as the servo applies them every step.
"""

import math

import numpy as np

from ait.compiled import F, V, compiled
from services.servo.task_space import joint_velocities


@compiled(F(F, F, F))
def braking_speed(distance: float, decel: float, return_gain_per_s: float) -> float:
    """The fastest approach to a boundary ``distance`` away from which one can still stop on it at
    ``decel``: sqrt(2 a d); beyond the boundary (d < 0), a required speed back, gain x d."""
    return math.sqrt(2.0 * decel * distance) if distance >= 0.0 else return_gain_per_s * distance


@compiled(V(V, V, V, V, V, F))
def _braked(position, velocity, lower, upper, decel, return_gain_per_s):
    """Each component of ``velocity`` within the braking speeds toward its two boundaries."""
    out = np.empty(len(velocity))
    for i in range(len(velocity)):
        fastest_down = braking_speed(position[i] - lower[i], decel[i], return_gain_per_s)
        fastest_up = braking_speed(upper[i] - position[i], decel[i], return_gain_per_s)
        out[i] = min(max(velocity[i], -fastest_down), fastest_up)
    return out


@compiled(V(V, V, V, V, F, F))
def clip_to_box(position: np.ndarray, velocity: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                decel: float, return_gain_per_s: float) -> np.ndarray:
    """``velocity`` (3,) with each component toward a face of the box cut to the braking speed there,
    so the point stops on the faces (and edges and corners: the axes are independent)."""
    return _braked(position, velocity, lower, upper, np.full(len(position), decel), return_gain_per_s)


@compiled(V(V, V, V, V, V, F))
def clip_to_joint_range(q: np.ndarray, qd: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                        decel: np.ndarray, return_gain_per_s: float) -> np.ndarray:
    """Joint velocities slowed near the position limits, so that each joint brakes to a stop on them."""
    return _braked(q, qd, lower, upper, decel, return_gain_per_s)


def joint_velocities_in_range(jac: np.ndarray, twist: np.ndarray, weights: np.ndarray, damping: float,
                              secondary: np.ndarray, q: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                              decel: np.ndarray, return_gain_per_s: float) -> np.ndarray:
    """:func:`~services.servo.task_space.joint_velocities` within :func:`clip_to_joint_range`, the hand's
    motion kept: a joint that the range brakes is held at its braked speed and the task solved again with
    the others, as often as another is braked (the saturation in the null space of Flacco, De Luca and
    Khatib 2012, without its task scaling; :func:`box_scale` guards what remains). Braking one joint and
    leaving the others as they were turns the hand: an adversarial user's 1.3 cm/s upward became 0.7 m/s
    up, through the top of the workspace box."""
    qd = joint_velocities(jac, twist, weights, damping, secondary)
    braked = clip_to_joint_range(q, qd, lower, upper, decel, return_gain_per_s)
    if (braked == qd).all():  # as in most steps: no joint near its limits
        return braked
    held = np.zeros(len(qd), dtype=np.bool_)
    while True:
        braked = clip_to_joint_range(q, qd, lower, upper, decel, return_gain_per_s)
        newly = (braked != qd) & ~held
        if not newly.any():
            return braked
        held |= newly
        if held.all():
            return braked
        free = ~held
        qd = braked.copy()
        qd[free] = joint_velocities(np.ascontiguousarray(jac[:, free]), twist - jac[:, held] @ braked[held], weights,
                                    damping, np.ascontiguousarray(secondary[free]))


@compiled(F(V, V, V, V, F, F))
def box_scale(position: np.ndarray, velocity: np.ndarray, lower: np.ndarray, upper: np.ndarray, decel: float,
              tolerance: float) -> float:
    """The largest s in [0, 1] for which s x ``velocity`` (3,) approaches no face of the box faster than
    one can brake to a stop ``tolerance`` beyond it: the last guard of the box, behind the joint-space
    limits that can still turn the motion :func:`clip_to_box` allowed. Within the tolerance of a face
    the hand slides along it (a little outward drift of the least squares passes); only motion that
    would carry it past the tolerance is slowed, all joints alike."""
    scale = 1.0
    for i in range(len(position)):
        fastest_up = braking_speed(max(upper[i] - position[i] + tolerance, 0.0), decel, 0.0)
        fastest_down = braking_speed(max(position[i] - lower[i] + tolerance, 0.0), decel, 0.0)
        if velocity[i] > fastest_up:
            scale = min(scale, fastest_up / velocity[i])
        elif -velocity[i] > fastest_down:
            scale = min(scale, fastest_down / -velocity[i])
    return scale


@compiled(V(V, V))
def scale_to_speed_limits(qd: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """``qd`` scaled as a whole below ``limits``: the direction, and so the hand's path, is kept."""
    excess = np.max(np.abs(qd) / limits)
    return qd / excess if excess > 1.0 else qd.copy()


@compiled(V(V, V, V, F))
def limit_acceleration(qd: np.ndarray, previous: np.ndarray, limits: np.ndarray,
                       dt: float) -> np.ndarray:
    """``qd`` changed from ``previous`` by at most ``limits`` x dt per joint."""
    step = limits * dt
    return previous + np.minimum(np.maximum(qd - previous, -step), step)
