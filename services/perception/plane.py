"""The supporting plane (the table top) by RANSAC, and the points standing on it.

RANSAC runs on a voxel-downsampled cloud: the table dominates the view, so a few thousand evenly
spread points find it as well as the whole cloud does, at a fraction of the cost, and no part of the
image (near rows, which the camera samples densely) outweighs the rest. The arm and the objects
only hide parts of the table, so the largest plane stays the table; one that is not close to
horizontal means the table is not in view, and the frame is refused.
"""

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from ait.runtime.params import param
from services.perception.cloud import BadFrame


@dataclass(frozen=True)
class PlaneParams:
    voxel_m: float = param(0.015, "RANSAC's cloud: one point per voxel of this size")
    inlier_m: float = param(0.01, "a point this close to the plane is on it (the noise at 1.5 m is a few mm)")
    iterations: int = param(60, "RANSAC draws (60 miss a table that holds most points with odds below 1e-6)")
    max_tilt_rad: float = param(0.17, "a plane tilted more than this from the world's up is not a table")
    margin_m: float = param(0.012, "a point must stand this far above the plane to belong on it")
    height_cap_m: float = param(0.5, "nothing taller stands on the table; what is above is the arm")


@dataclass(frozen=True)
class Plane:
    normal: np.ndarray  # (3,) unit, world frame, pointing up (away from the table's underside)
    offset_m: float  # n . p + offset_m is a point's height above the plane

    def heights_m(self, points_m: np.ndarray) -> np.ndarray:
        return points_m @ self.normal + self.offset_m


def find_table(points_m: np.ndarray, params: PlaneParams = PlaneParams()) -> Plane:
    """The table's plane in a world-frame cloud; ``BadFrame`` when no near-horizontal plane is found."""
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points_m)).voxel_down_sample(params.voxel_m)
    if len(cloud.points) < 3:
        raise BadFrame(f"too few points ({len(cloud.points)} voxels) to find the table")
    _, inliers = cloud.segment_plane(params.inlier_m, 3, params.iterations)
    plane = _fitted(np.asarray(cloud.points)[inliers])
    tilt = np.arccos(np.clip(plane.normal[2], -1.0, 1.0))
    if tilt > params.max_tilt_rad:
        raise BadFrame(f"no table in view: the largest plane is tilted {np.degrees(tilt):.0f} deg from horizontal")
    return plane


def standing_on(plane: Plane, points_m: np.ndarray, params: PlaneParams = PlaneParams()) -> np.ndarray:
    """Boolean mask (N,) of the points above the plane by more than the margin and below the cap."""
    heights = plane.heights_m(points_m)
    return (heights > params.margin_m) & (heights < params.height_cap_m)


def _fitted(points_m: np.ndarray) -> Plane:
    """The least-squares plane through RANSAC's inliers: RANSAC's own plane passes through three
    noisy points, which tilts it by millimetres across the table."""
    centre = points_m.mean(axis=0)
    normal = np.linalg.svd(points_m - centre, full_matrices=False)[2][-1]
    normal = normal if normal[2] > 0 else -normal
    return Plane(normal, -float(normal @ centre))
