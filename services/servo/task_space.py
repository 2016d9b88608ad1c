"""From a desired end-effector motion to joint velocities: pose errors as twists, weighted damped
least squares, and the nullspace in which secondary objectives may move the arm.

Twists are (6,) world-frame vectors, linear (m/s) then angular (rad/s); rotations are 3x3 matrices.
"""

import math

import numpy as np

from ait.compiled import F, M, V, compiled

REGULARISATION = 1e-12  # of J J^T in the nullspace projection: keeps it defined at a singularity


@compiled(F(V))
def length(vector: np.ndarray) -> float:
    """The Euclidean norm."""
    return math.sqrt(np.sum(vector * vector))


@compiled(V(V, F))
def clip_norm(vector: np.ndarray, limit: float) -> np.ndarray:
    """``vector`` shortened to at most ``limit`` in length, direction kept."""
    norm = length(vector)
    return vector * (limit / norm) if norm > limit else vector.copy()


@compiled(V(M))
def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """The rotation vector (axis x angle, angle in [0, pi]) of a rotation matrix."""
    cos = min(max((rotation[0, 0] + rotation[1, 1] + rotation[2, 2] - 1.0) / 2.0, -1.0), 1.0)
    twice_sin_axis = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0],
                               rotation[1, 0] - rotation[0, 1]])
    sin = length(twice_sin_axis) / 2.0
    if sin > 1e-6:
        return math.atan2(sin, cos) * twice_sin_axis / (2.0 * sin)
    if cos > 0.0:  # a small angle: the skew part is the vector
        return twice_sin_axis / 2.0
    outer = (rotation + np.eye(3)) / 2.0  # a half turn: axis axis^T
    k = np.argmax(np.diag(outer))
    return np.pi * outer[:, k] / np.sqrt(outer[k, k])


@compiled(V(M, M))
def rotation_error(goal: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The rotation vector (world frame, rad) that turns ``current`` into ``goal``."""
    return rotation_vector(np.ascontiguousarray(goal) @ np.ascontiguousarray(current.T))


@compiled(M(M, V))
def rotated(rotation: np.ndarray, rotation_vector: np.ndarray) -> np.ndarray:
    """``rotation`` turned further by a world-frame rotation vector (Rodrigues' formula, cos I + sin K +
    (1 - cos) k k^T)."""
    angle = length(rotation_vector)
    if angle == 0.0:
        return rotation.copy()
    x, y, z = rotation_vector[0] / angle, rotation_vector[1] / angle, rotation_vector[2] / angle
    cos, sin = math.cos(angle), math.sin(angle)
    versed = 1.0 - cos
    turn = np.array([[cos + versed * x * x, versed * x * y - sin * z, versed * x * z + sin * y],
                     [versed * x * y + sin * z, cos + versed * y * y, versed * y * z - sin * x],
                     [versed * x * z - sin * y, versed * y * z + sin * x, cos + versed * z * z]])
    return turn @ np.ascontiguousarray(rotation)


@compiled(V(M, V, V, F, V))
def joint_velocities(jac: np.ndarray, twist: np.ndarray, weights: np.ndarray, damping: float,
                     secondary: np.ndarray) -> np.ndarray:
    """The joint velocities minimising ||J qd - v||^2_W + lambda ||qd||^2 (near a singularity the damping gives
    up some tracking rather than ask for unbounded joint speeds), plus ``secondary`` projected by I - J^+ J,
    J^+ = J^T (J J^T)^-1, so that it does not move the end effector.

    The least squares is taken in its 6x6 form J^T W (J J^T W + lambda I)^-1 v. Compiled: as numpy calls on
    6x7 matrices, the per-call cost was most of the servo's 500 Hz step.
    """
    jac, jac_t = np.ascontiguousarray(jac), np.ascontiguousarray(jac.T)
    weighted = jac_t * weights
    identity = np.eye(jac.shape[0])
    task = np.linalg.solve(jac @ weighted + damping * identity, twist)
    moving = np.linalg.solve(jac @ jac_t + REGULARISATION * identity, jac @ np.ascontiguousarray(secondary))
    return weighted @ task + secondary - jac_t @ moving
