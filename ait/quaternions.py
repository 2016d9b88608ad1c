"""Unit quaternions (x, y, z, w), one at a time, in plain floats.

The assistance turns a few grasps a cycle at 50 Hz. scipy's Rotation costs tens of microseconds a
call, and on four numbers numpy's per-call cost is most of the work too (``np.moveaxis`` and
``np.stack`` were most of the numpy versions' time); floats are a fraction of either.
"""

import math
from collections.abc import Sequence

import numpy as np

Quaternion = tuple[float, float, float, float]


def multiply(a: Sequence[float], b: Sequence[float]) -> Quaternion:
    """a b: the rotation b, then a."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def dot(a: Sequence[float], b: Sequence[float]) -> float:
    """cos of half the angle between a and b, or minus that."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return ax * bx + ay * by + az * bz + aw * bw


def angle(a: Sequence[float], b: Sequence[float]) -> float:
    """The angle (rad, 0..pi) of the rotation from a to b; q and -q are one rotation."""
    return 2.0 * math.acos(min(abs(dot(a, b)), 1.0))


def to_matrix(q: Sequence[float]) -> np.ndarray:
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]], dtype=float)


def from_matrix(rotation: np.ndarray) -> Quaternion:
    """The quaternion (w >= 0) of one 3x3 rotation matrix, by the largest of the four squares
    (Shepperd's method): well conditioned at every angle."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = np.asarray(rotation, dtype=float).tolist()
    squares = (1 + r00 - r11 - r22, 1 - r00 + r11 - r22, 1 - r00 - r11 + r22, 1 + r00 + r11 + r22)
    k = squares.index(max(squares))  # the first of equals
    s = 2.0 * math.sqrt(squares[k])
    if k == 0:
        q = (s / 4, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s)
    elif k == 1:
        q = ((r01 + r10) / s, s / 4, (r12 + r21) / s, (r02 - r20) / s)
    elif k == 2:
        q = ((r02 + r20) / s, (r12 + r21) / s, s / 4, (r10 - r01) / s)
    else:
        q = ((r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, s / 4)
    return (-q[0], -q[1], -q[2], -q[3]) if q[3] < 0 else q


def rotation_vector(q: Sequence[float]) -> tuple[float, float, float]:
    """The rotation's axis times its angle (rad, 0..pi), as scipy's ``as_rotvec``; q and -q give the same."""
    x, y, z, w = q
    if w < 0.0:
        x, y, z, w = -x, -y, -z, -w
    sin_half = math.sqrt(x * x + y * y + z * z)
    scale = 2.0 * math.atan2(sin_half, w) / sin_half if sin_half > 0.0 else 2.0
    return scale * x, scale * y, scale * z
