"""A CAMERA_RGBD frame's raw fields checked and turned into depth, and depth into world points.

Takes plain arguments rather than the LCM type, so that the stages run on any source of frames
(the mirror in tests, a log, a driver). A frame that cannot be used raises :class:`BadFrame`
with the reason, for the service to skip and count it.

Every pixel's ray in the world depends only on the camera (intrinsics and pose), which does not
change from frame to frame: the rays are worked out once per camera and kept (a few cameras), so
that a frame's points cost one multiply-add per pixel with a reading.
"""

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.images import ImageError, decode_depth
from ait.pinhole import Intrinsics

UNIT_QUATERNION_TOLERANCE = 1e-3  # the message carries doubles: a larger error is a broken sender


class BadFrame(ValueError):
    """A frame perception cannot use; ``reason`` says why, in words fit for a log."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True, eq=False)
class DepthFrame:
    depth_m: np.ndarray  # (height, width) along the optical axis; 0: no reading
    intrinsics: Intrinsics
    camera2world: np.ndarray  # (4, 4), optical frame: x right, y down, z forward


def decode_frame(width: int, height: int, fx: float, fy: float, cx: float, cy: float,
                 position: Sequence[float], orientation: Sequence[float], depth_scale: float,
                 depth: bytes, depth_encoding: int = msgs.camera_rgbd_t.DEPTH_RAW) -> DepthFrame:
    """The depth image and the camera of one frame, from CAMERA_RGBD's fields (depth: uint16
    little-endian, row-major, encoded as ``depth_encoding`` says; orientation: quaternion x, y, z, w
    of camera2world)."""
    if width <= 0 or height <= 0:
        raise BadFrame(f"image size {width}x{height} is not positive")
    if not np.all(np.isfinite([fx, fy, cx, cy])) or fx <= 0 or fy <= 0:
        raise BadFrame(f"intrinsics fx={fx}, fy={fy}, cx={cx}, cy={cy} are not finite with positive focal lengths")
    if not np.all(np.isfinite([*position, *orientation])):
        raise BadFrame(f"camera pose {tuple(position)}, {tuple(orientation)} is not finite")
    if abs(np.linalg.norm(orientation) - 1.0) > UNIT_QUATERNION_TOLERANCE:
        raise BadFrame(f"camera orientation {tuple(orientation)} is not a unit quaternion")
    if not np.isfinite(depth_scale) or depth_scale <= 0:
        raise BadFrame(f"depth_scale {depth_scale} is not a positive number of metres per unit")
    try:
        units = decode_depth(depth, depth_encoding, width, height)
    except ImageError as exc:
        raise BadFrame(str(exc)) from None
    if not units.any():
        raise BadFrame("depth has no reading (every pixel is 0)")
    camera2world = np.eye(4)
    camera2world[:3, :3] = Rotation.from_quat(orientation).as_matrix()
    camera2world[:3, 3] = position
    return DepthFrame(units * depth_scale, Intrinsics(width, height, fx, fy, cx, cy), camera2world)


def points_from_depth(depth_m: np.ndarray, intrinsics: Intrinsics,
                      camera2world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World points (N, 3) of the pixels with a reading, and those pixels' flat indices (N,)
    into the row-major image, so that later stages can go back to the image."""
    pixels = np.flatnonzero(depth_m)
    z = depth_m.reshape(-1)[pixels]
    points = world_rays(intrinsics, camera2world)[pixels]  # a copy, scaled and shifted in place
    points *= z[:, None]
    points += camera2world[:3, 3]
    return points, pixels


def world_rays(intrinsics: Intrinsics, camera2world: np.ndarray) -> np.ndarray:
    """(height * width, 3) each pixel's ray in the world frame, row-major, scaled so that the point
    at depth z (along the optical axis) is the camera's position plus z times it; read-only, and
    kept for the last few cameras."""
    return _world_rays(intrinsics, np.asarray(camera2world, float)[:3, :3].tobytes())


@functools.lru_cache(maxsize=4)
def _world_rays(intrinsics: Intrinsics, rotation: bytes) -> np.ndarray:
    rows, cols = np.divmod(np.arange(intrinsics.width * intrinsics.height), intrinsics.width)
    in_camera = np.column_stack([(cols - intrinsics.cx) / intrinsics.fx, (rows - intrinsics.cy) / intrinsics.fy,
                                 np.ones(cols.size)])
    rays = in_camera @ np.frombuffer(rotation).reshape(3, 3).T
    rays.setflags(write=False)
    return rays
