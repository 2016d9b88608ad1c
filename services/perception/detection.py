"""What recognition finds in one frame and tracking follows across frames: the seam between them."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Detection:
    """One recognised object in one frame, world frame."""

    type: str  # model-library object type
    position_m: np.ndarray  # (3,) object frame origin
    orientation_xyzw: np.ndarray  # (4,) unit quaternion, object frame to world
    score: float  # 0 .. 1, fit of the pose (1 = perfect)
