"""Limits that hold whatever the target asks: the workspace box, joint positions, speeds and
accelerations. The position limits brake at a deceleration the acceleration limit allows, so that
the acceleration limit, applied last, never carries the reference past them. Compiled
(:mod:`ait.compiled`), as the servo applies them every step.
"""

import math

import numpy as np

from ait.compiled import F, V, compiled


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
