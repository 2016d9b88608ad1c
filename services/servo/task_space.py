"""From a desired end-effector motion to joint velocities: pose errors as twists, weighted damped
least squares, and the nullspace in which secondary objectives may move the arm.

Twists are (6,) world-frame vectors, linear (m/s) then angular (rad/s); rotations are 3x3 matrices.
"""

import numpy as np


def clip_norm(vector: np.ndarray, limit: float) -> np.ndarray:
    """``vector`` shortened to at most ``limit`` in length, direction kept."""
    norm = float(np.linalg.norm(vector))
    return vector * (limit / norm) if norm > limit else vector


def rotation_error(goal: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The rotation vector (world frame, rad) that turns ``current`` into ``goal``."""
    return rotation_vector(goal @ current.T)


def rotated(rotation: np.ndarray, rotation_vector: np.ndarray) -> np.ndarray:
    """``rotation`` turned further by a world-frame rotation vector (Rodrigues' formula)."""
    angle = float(np.linalg.norm(rotation_vector))
    if angle == 0.0:
        return rotation
    k = _skew(rotation_vector / angle)
    return (np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * k @ k) @ rotation


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """The rotation vector (axis x angle, angle in [0, pi]) of a rotation matrix. In numpy rather than
    scipy: at 500 Hz, scipy's object overhead is a large part of the servo's time."""
    cos = np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0)
    twice_sin_axis = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0],
                               rotation[1, 0] - rotation[0, 1]])
    sin = np.linalg.norm(twice_sin_axis) / 2.0
    if sin > 1e-6:
        return np.arctan2(sin, cos) * twice_sin_axis / (2.0 * sin)
    if cos > 0.0:  # a small angle: the skew part is the vector
        return twice_sin_axis / 2.0
    outer = (rotation + np.eye(3)) / 2.0  # a half turn: axis axis^T
    k = int(np.argmax(np.diag(outer)))
    return np.pi * outer[:, k] / np.sqrt(outer[k, k])


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def damped_least_squares(jac: np.ndarray, twist: np.ndarray, weights: np.ndarray, damping: float) -> np.ndarray:
    """Joint velocities minimising ||J qd - v||^2_W + lambda ||qd||^2: near a singularity the damping
    gives up some tracking rather than asking for unbounded joint speeds."""
    weighted = jac.T * weights
    return np.linalg.solve(weighted @ jac + damping * np.eye(jac.shape[1]), weighted @ twist)


def nullspace_projector(jac: np.ndarray, regularisation: float = 1e-12) -> np.ndarray:
    """I - J^+ J, with J^+ = J^T (J J^T)^-1: joint velocities projected by it do not move the end
    effector (the tiny regularisation only keeps the solve defined at a singularity)."""
    return np.eye(jac.shape[1]) - jac.T @ np.linalg.solve(jac @ jac.T + regularisation * np.eye(jac.shape[0]), jac)
