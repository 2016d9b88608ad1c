"""From a desired end-effector motion to joint velocities: pose errors as twists, weighted damped
least squares, and the nullspace in which secondary objectives may move the arm.

Twists are (6,) world-frame vectors, linear (m/s) then angular (rad/s); rotations are 3x3 matrices.
"""

import functools
import math

import numpy as np


def length(vector: np.ndarray) -> float:
    """The Euclidean norm, in floats: on a 3-vector, np.linalg.norm costs several times more."""
    return math.hypot(*vector.tolist())


def clip_norm(vector: np.ndarray, limit: float) -> np.ndarray:
    """``vector`` shortened to at most ``limit`` in length, direction kept."""
    norm = length(vector)
    return vector * (limit / norm) if norm > limit else vector


def rotation_error(goal: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The rotation vector (world frame, rad) that turns ``current`` into ``goal``."""
    return rotation_vector(goal @ current.T)


def rotated(rotation: np.ndarray, rotation_vector: np.ndarray) -> np.ndarray:
    """``rotation`` turned further by a world-frame rotation vector (Rodrigues' formula, cos I + sin K +
    (1 - cos) k k^T, in floats: numpy's per-call cost dominates on 3x3 matrices at 500 Hz)."""
    angle = length(rotation_vector)
    if angle == 0.0:
        return rotation
    x, y, z = (rotation_vector / angle).tolist()
    cos, sin = math.cos(angle), math.sin(angle)
    versed = 1.0 - cos
    turn = np.array([[cos + versed * x * x, versed * x * y - sin * z, versed * x * z + sin * y],
                     [versed * x * y + sin * z, cos + versed * y * y, versed * y * z - sin * x],
                     [versed * x * z - sin * y, versed * y * z + sin * x, cos + versed * z * z]])
    return turn @ rotation


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """The rotation vector (axis x angle, angle in [0, pi]) of a rotation matrix. In floats rather than
    scipy or numpy: at 500 Hz, their per-call overhead is a large part of the servo's time."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation.tolist()
    cos = min(max((r00 + r11 + r22 - 1.0) / 2.0, -1.0), 1.0)
    twice_sin_axis = np.array([r21 - r12, r02 - r20, r10 - r01])
    sin = length(twice_sin_axis) / 2.0
    if sin > 1e-6:
        return math.atan2(sin, cos) * twice_sin_axis / (2.0 * sin)
    if cos > 0.0:  # a small angle: the skew part is the vector
        return twice_sin_axis / 2.0
    outer = (rotation + np.eye(3)) / 2.0  # a half turn: axis axis^T
    k = int(np.argmax(np.diag(outer)))
    return np.pi * outer[:, k] / np.sqrt(outer[k, k])


def joint_velocities(jac: np.ndarray, twist: np.ndarray, weights: np.ndarray, damping: float,
                     secondary: np.ndarray, regularisation: float = 1e-12) -> np.ndarray:
    """The joint velocities minimising ||J qd - v||^2_W + lambda ||qd||^2 (near a singularity the damping gives
    up some tracking rather than ask for unbounded joint speeds), plus ``secondary`` projected by I - J^+ J,
    J^+ = J^T (J J^T)^-1, so that it does not move the end effector (the tiny regularisation only keeps
    that solve defined at a singularity).

    The least squares is taken in its 6x6 form J^T W (J J^T W + lambda I)^-1 v, so that both systems go to
    one batched solve: numpy's per-call cost is most of the time here.
    """
    weighted = jac.T * weights
    identity = _identity(jac.shape[0])
    systems = np.array([jac @ weighted + damping * identity, jac @ jac.T + regularisation * identity])
    task, moving = np.linalg.solve(systems, np.array([twist, jac @ secondary])[:, :, None])[:, :, 0]
    return weighted @ task + secondary - jac.T @ moving


@functools.cache
def _identity(n: int) -> np.ndarray:
    """np.eye(n), made once: read only."""
    identity = np.eye(n)
    identity.flags.writeable = False
    return identity
