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


@compiled(V(M, V))
def solve(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """x with matrix x = vector, by Gaussian elimination with partial pivoting."""
    n = len(vector)
    a, b = matrix.copy(), vector.copy()
    for col in range(n):
        pivot = col + np.argmax(np.abs(a[col:, col]))
        if a[pivot, col] == 0.0:
            raise np.linalg.LinAlgError("singular matrix")
        for c in range(n):
            a[col, c], a[pivot, c] = a[pivot, c], a[col, c]
        b[col], b[pivot] = b[pivot], b[col]
        for r in range(col + 1, n):
            factor = a[r, col] / a[col, col]
            for c in range(col, n):
                a[r, c] -= factor * a[col, c]
            b[r] -= factor * b[col]
    x = np.empty(n)
    for r in range(n - 1, -1, -1):
        total = b[r]
        for c in range(r + 1, n):
            total -= a[r, c] * x[c]
        x[r] = total / a[r, r]
    return x


@compiled(V(M, V, V, F, V))
def joint_velocities(jac: np.ndarray, twist: np.ndarray, weights: np.ndarray, damping: float,
                     secondary: np.ndarray) -> np.ndarray:
    """The joint velocities minimising ||J qd - v||^2_W + lambda ||qd||^2 (near a singularity the damping gives
    up some tracking rather than ask for unbounded joint speeds), plus ``secondary`` projected by I - J^+ J,
    J^+ = J^T (J J^T)^-1, so that it does not move the end effector.

    The least squares is taken in its 6x6 form J^T W (J J^T W + lambda I)^-1 v; the products are written out
    as loops, as BLAS and LAPACK calls on 6x7 matrices cost more than the arithmetic.
    """
    rows, cols = jac.shape
    weighted_gram, gram = np.empty((rows, rows)), np.empty((rows, rows))  # J W J^T + lambda I, J J^T + eps I
    moved = np.zeros(rows)  # J secondary
    for i in range(rows):
        for k in range(rows):
            total = 0.0
            for j in range(cols):
                total += jac[i, j] * jac[k, j]
            weighted_gram[i, k], gram[i, k] = total * weights[k], total
        weighted_gram[i, i] += damping
        gram[i, i] += REGULARISATION
        for j in range(cols):
            moved[i] += jac[i, j] * secondary[j]
    task, moving = solve(weighted_gram, twist), solve(gram, moved)
    qd = secondary.copy()
    for j in range(cols):
        for i in range(rows):
            qd[j] += jac[i, j] * (weights[i] * task[i] - moving[i])
    return qd
