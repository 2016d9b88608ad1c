"""A pinhole camera's intrinsics, as CAMERA_RGBD carries them: shared by the camera, which renders
with them, and perception, which turns depth pixels back into points.

Pixels: u right, v down, (0, 0) the centre of the top-left pixel; the optical frame has x right, y
down and z forward along the optical axis.
"""

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Intrinsics:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_fov(cls, width: int, height: int, vertical_fov_rad: float) -> "Intrinsics":
        """Square pixels, principal point at the image centre."""
        f = (height / 2) / math.tan(vertical_fov_rad / 2)
        return cls(width, height, f, f, (width - 1) / 2, (height - 1) / 2)
