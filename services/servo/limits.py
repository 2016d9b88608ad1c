"""Limits that hold whatever the target asks: the workspace box, joint positions, speeds and
accelerations. The position limits brake at a deceleration the acceleration limit allows, so that
the acceleration limit, applied last, never carries the reference past them."""

import math
from collections.abc import Sequence

import numpy as np


def braking_speed(distance: float, decel: float, return_gain_per_s: float) -> float:
    """The fastest approach to a boundary ``distance`` away from which one can still stop on it at
    ``decel``: sqrt(2 a d); beyond the boundary (d < 0), a required speed back, gain x d."""
    return math.sqrt(2.0 * decel * distance) if distance >= 0.0 else return_gain_per_s * distance


def clip_to_box(position: np.ndarray, velocity: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                decel: float, return_gain_per_s: float) -> np.ndarray:
    """``velocity`` (3,) with each component toward a face of the box cut to the braking speed there,
    so the point stops on the faces (and edges and corners: the axes are independent)."""
    return _braked(position, velocity, lower, upper, (decel,) * len(position), return_gain_per_s)


def clip_to_joint_range(q: np.ndarray, qd: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                        decel: np.ndarray, return_gain_per_s: float) -> np.ndarray:
    """Joint velocities slowed near the position limits, so that each joint brakes to a stop on them."""
    return _braked(q, qd, lower, upper, decel.tolist(), return_gain_per_s)


def _braked(position: np.ndarray, velocity: np.ndarray, lower: np.ndarray, upper: np.ndarray,
            decel: Sequence[float], return_gain_per_s: float) -> np.ndarray:
    """Each component of ``velocity`` within the braking speeds toward its two boundaries; in floats, as
    numpy's per-call cost is most of the time on 3 or 7 values."""
    gain = return_gain_per_s
    rows = zip(position.tolist(), velocity.tolist(), lower.tolist(), upper.tolist(), decel)
    return np.array([min(max(speed, -braking_speed(x - low, a, gain)), braking_speed(high - x, a, gain))
                     for x, speed, low, high, a in rows])


def scale_to_speed_limits(qd: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """``qd`` scaled as a whole below ``limits``: the direction, and so the hand's path, is kept."""
    excess = float((np.abs(qd) / limits).max())
    return qd / excess if excess > 1.0 else qd


def limit_acceleration(qd: np.ndarray, previous: np.ndarray, limits: np.ndarray, dt: float) -> np.ndarray:
    """``qd`` changed from ``previous`` by at most ``limits`` x dt per joint."""
    step = limits * dt
    return previous + (qd - previous).clip(-step, step)
