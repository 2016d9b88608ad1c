"""Limits that hold whatever the target asks: the workspace box, joint positions, speeds and
accelerations. The position limits brake at a deceleration the acceleration limit allows, so that
the acceleration limit, applied last, never carries the reference past them."""

import numpy as np


def braking_speed(distance: np.ndarray, decel: np.ndarray, return_gain_per_s: float) -> np.ndarray:
    """The fastest approach to a boundary ``distance`` away from which one can still stop on it at
    ``decel``: sqrt(2 a d); beyond the boundary (d < 0), a required speed back, gain x d."""
    inside = np.sqrt(2.0 * decel * np.maximum(distance, 0.0))
    return np.where(distance >= 0.0, inside, return_gain_per_s * distance)


def clip_to_box(position: np.ndarray, velocity: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                decel: float, return_gain_per_s: float) -> np.ndarray:
    """``velocity`` (3,) with each component toward a face of the box cut to the braking speed there,
    so the point stops on the faces (and edges and corners: the axes are independent)."""
    up = braking_speed(upper - position, decel, return_gain_per_s)
    down = braking_speed(position - lower, decel, return_gain_per_s)
    return np.clip(velocity, -down, up)


def clip_to_joint_range(q: np.ndarray, qd: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                        decel: np.ndarray, return_gain_per_s: float) -> np.ndarray:
    """Joint velocities slowed near the position limits, so that each joint brakes to a stop on them."""
    return np.clip(qd, -braking_speed(q - lower, decel, return_gain_per_s),
                   braking_speed(upper - q, decel, return_gain_per_s))


def scale_to_speed_limits(qd: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """``qd`` scaled as a whole below ``limits``: the direction, and so the hand's path, is kept."""
    excess = float(np.max(np.abs(qd) / limits))
    return qd / excess if excess > 1.0 else qd


def limit_acceleration(qd: np.ndarray, previous: np.ndarray, limits: np.ndarray, dt: float) -> np.ndarray:
    """``qd`` changed from ``previous`` by at most ``limits`` x dt per joint."""
    return previous + np.clip(qd - previous, -limits * dt, limits * dt)
