"""The camera's geometry: where it looks from, its pinhole intrinsics, the part of the picture a body
can cover, and PyBullet's depth buffer turned into metric depth.

Frames: the camera (optical) frame has x right, y down, z forward along the optical axis;
``camera2world`` maps it to the world frame (WAM base, z up).
"""

import itertools
import math

import numpy as np

from ait.pinhole import Intrinsics

_CORNERS = np.array(list(itertools.product((0, 1), repeat=3)))  # a box's 8: its low (0) or high (1) x, y, z


def camera2world_from_look_at(position: np.ndarray, target: np.ndarray,
                              world_up: np.ndarray = np.array([0.0, 0.0, 1.0])) -> np.ndarray:
    """4x4 pose of a camera at ``position`` whose optical axis points at ``target``, image rows
    running downward (against ``world_up``)."""
    z = np.asarray(target, float) - np.asarray(position, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, world_up)
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("the camera looks straight along world_up: its image rows are undefined")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([x, y, z])
    pose[:3, 3] = position
    return pose


def opengl_view_matrix(camera2world: np.ndarray) -> list[float]:
    """PyBullet's view matrix (column-major world2camera in OpenGL's frame: x right, y up, -z forward)."""
    optical2opengl = np.diag([1.0, -1.0, -1.0, 1.0])
    world2opengl = optical2opengl @ np.linalg.inv(camera2world)
    return world2opengl.T.reshape(-1).tolist()


def opengl_projection_matrix(intrinsics: Intrinsics, near_m: float, far_m: float) -> list[float]:
    """PyBullet's projection matrix (column-major) for the pinhole intrinsics."""
    w, h = intrinsics.width, intrinsics.height
    projection = np.array([
        [2 * intrinsics.fx / w, 0.0, 1 - 2 * (intrinsics.cx + 0.5) / w, 0.0],
        [0.0, 2 * intrinsics.fy / h, 2 * (intrinsics.cy + 0.5) / h - 1, 0.0],
        [0.0, 0.0, -(far_m + near_m) / (far_m - near_m), -2 * far_m * near_m / (far_m - near_m)],
        [0.0, 0.0, -1.0, 0.0],
    ])
    return projection.T.reshape(-1).tolist()


def depth_from_buffer(buffer: np.ndarray, near_m: float, far_m: float) -> np.ndarray:
    """Metric depth along the optical axis from OpenGL's non-linear [0, 1] depth buffer."""
    return far_m * near_m / (far_m - (far_m - near_m) * buffer)


def image_window(boxes_m: np.ndarray, world2camera: np.ndarray, intrinsics: Intrinsics,
                 margin_px: int) -> tuple[slice, slice] | None:
    """The rows and columns of the picture outside which nothing within the axis-aligned ``boxes_m``
    ((n, 2, 3): each box's lowest and highest corner, world frame) can show, ``margin_px`` wider on
    each side; None when nothing can show. A box must be wholly in front of the camera for its
    corners to bound its picture: when one is not, the whole picture."""
    if len(boxes_m) == 0:
        return None
    k = intrinsics
    corners = np.asarray(boxes_m)[:, _CORNERS, [0, 1, 2]].reshape(-1, 3)
    in_camera = corners @ world2camera[:3, :3].T + world2camera[:3, 3]
    x, y, z = in_camera.T
    if np.any(z <= 0.0):
        return slice(0, k.height), slice(0, k.width)
    u, v = k.fx * x / z + k.cx, k.fy * y / z + k.cy
    rows = slice(max(0, math.floor(v.min()) - margin_px), min(k.height, math.ceil(v.max()) + margin_px + 1))
    cols = slice(max(0, math.floor(u.min()) - margin_px), min(k.width, math.ceil(u.max()) + margin_px + 1))
    return (rows, cols) if rows.start < rows.stop and cols.start < cols.stop else None
