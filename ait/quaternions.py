"""Unit quaternions (x, y, z, w) in plain numpy, vectorised over leading axes.

scipy's Rotation does the same with a per-call cost of tens of microseconds, which is most of a
50 Hz assistance step that turns a few grasps a cycle; these are a few numpy operations.
"""

import numpy as np


def multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a b: the rotation b, then a."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def angle(a: np.ndarray, b: np.ndarray) -> float:
    """The angle (rad, 0..pi) of the rotation from a to b; q and -q are one rotation."""
    return 2.0 * float(np.arccos(min(abs(float(np.dot(a, b))), 1.0)))


def to_matrix(q: np.ndarray) -> np.ndarray:
    x, y, z, w = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1)], axis=-2)


def from_matrix(rotation: np.ndarray) -> np.ndarray:
    """The quaternion (w >= 0) of one 3x3 rotation matrix, by the largest of the four squares
    (Shepperd's method): well conditioned at every angle."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = np.asarray(rotation, dtype=float).tolist()
    squares = (1 + r00 - r11 - r22, 1 - r00 + r11 - r22, 1 - r00 - r11 + r22, 1 + r00 + r11 + r22)
    k = int(np.argmax(squares))
    s = 2.0 * np.sqrt(squares[k])
    q = {0: (s / 4, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s),
         1: ((r01 + r10) / s, s / 4, (r12 + r21) / s, (r02 - r20) / s),
         2: ((r02 + r20) / s, (r12 + r21) / s, s / 4, (r10 - r01) / s),
         3: ((r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, s / 4)}[k]
    q = np.array(q)
    return -q if q[3] < 0 else q
