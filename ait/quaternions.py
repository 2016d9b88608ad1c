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
    """The quaternion (w >= 0) of one 3x3 rotation matrix, as scipy's ``Rotation.from_matrix`` to
    the bit: from the largest of the diagonal and the trace, so well conditioned at every angle, then
    normalised."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = np.asarray(rotation, dtype=float).tolist()
    trace = m00 + m11 + m22
    largest = (m00, m11, m22, trace)
    k = largest.index(max(largest))  # the first of equals
    if k == 0:
        q = (1 - trace + 2 * m00, m10 + m01, m20 + m02, m21 - m12)
    elif k == 1:
        q = (m10 + m01, 1 - trace + 2 * m11, m21 + m12, m02 - m20)
    elif k == 2:
        q = (m20 + m02, m21 + m12, 1 - trace + 2 * m22, m10 - m01)
    else:
        q = (m21 - m12, m02 - m20, m10 - m01, 1 + trace)
    norm = math.sqrt(dot(q, q))
    x, y, z, w = (v / norm for v in q)
    return (-x, -y, -z, -w) if w < 0 else (x, y, z, w)


def rotation_vector(q: Sequence[float]) -> tuple[float, float, float]:
    """The rotation's axis times its angle (rad, 0..pi), as scipy's ``as_rotvec`` to the bit; q and -q
    give the same."""
    x, y, z, w = q
    if w < 0.0:
        x, y, z, w = -x, -y, -z, -w
    angle = 2 * math.atan2(math.sqrt(x * x + y * y + z * z), w)
    if angle <= 1e-3:  # angle / sin(angle / 2) by its series
        squared = angle * angle
        scale = 2 + squared / 12 + 7 * squared * squared / 2880
    else:
        scale = angle / math.sin(angle / 2)
    return scale * x, scale * y, scale * z
