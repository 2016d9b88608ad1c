"""3-vectors in plain floats, for the arithmetic of every command: on three numbers numpy's per-call
cost is most of the work. The sums run in numpy's order (x, y, z), so the results are numpy's."""

import math
from collections.abc import Sequence

Vec3 = Sequence[float]


def dot(a: Vec3, b: Vec3) -> float:
    ax, ay, az = a
    bx, by, bz = b
    return ax * bx + ay * by + az * bz


def difference(a: Vec3, b: Vec3) -> tuple[float, float, float]:
    """a - b."""
    ax, ay, az = a
    bx, by, bz = b
    return ax - bx, ay - by, az - bz


def distance(a: Vec3, b: Vec3) -> float:
    dx, dy, dz = difference(a, b)
    return math.sqrt(dx * dx + dy * dy + dz * dz)
