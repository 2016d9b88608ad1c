"""The camera's geometry: where it looks from, its pinhole intrinsics, and PyBullet's depth buffer
turned into metric depth.

Frames: the camera (optical) frame has x right, y down, z forward along the optical axis;
``camera2world`` maps it to the world frame (WAM base, z up).
"""


import numpy as np

from ait.pinhole import Intrinsics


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
