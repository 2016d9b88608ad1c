"""The supporting plane (the table top) by RANSAC, and the points standing on it.

RANSAC runs on a voxel-downsampled cloud: the table dominates the view, so a few thousand evenly
spread points find it as well as the whole cloud does, at a fraction of the cost, and no part of the
image (near rows, which the camera samples densely) outweighs the rest. The arm and the objects
only hide parts of the table, so the largest plane stays the table; one that is not close to
horizontal means the table is not in view, and the frame is refused.

The table does not move from frame to frame, so a table found once is kept, without RANSAC, for as
long as each frame still shows it as it was (:func:`table_in`): as many of the frame's points on it,
give or take, and the plane through those points (least squares) the same as in the frame it was
found in, within a small tilt and shift. A table moved, tilted or hidden is found afresh. The
comparison is between the same measures on both frames (every point on it, not a voxel-thinned
cloud), which carry the same small biases of the camera's noise.
"""

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from ait.runtime.params import param
from services.perception.cloud import BadFrame

SEEN_POINTS = 10_000  # about as many of a frame's points tell whether it shows the known table
RANSAC_SEED = 0  # open3d's draws start from it on every call: the same frame, the same table


@dataclass(frozen=True)
class PlaneParams:
    voxel_m: float = param(0.015, "RANSAC's cloud: one point per voxel of this size")
    inlier_m: float = param(0.01, "a point this close to the plane is on it (the noise at 1.5 m is a few mm)")
    iterations: int = param(60, "RANSAC draws (60 miss a table that holds most points with odds below 1e-6)")
    max_tilt_rad: float = param(0.17, "a plane tilted more than this from the world's up is not a table")
    margin_m: float = param(0.012, "a point must stand this far above the plane to belong on it")
    height_cap_m: float = param(0.5, "nothing taller stands on the table; what is above is the arm")
    keep_share: float = param(0.8, "a table found earlier is kept while this much of the share of a frame's "
                                   "points on it when found still lies on it")
    keep_tilt_rad: float = param(0.0035, "and while the plane through those points is tilted less than this "
                                         "from the one when found (0.2 deg; frame to frame 0.03 at most)")
    keep_shift_m: float = param(0.001, "and shifted less than this along its normal (frame to frame 0.2 mm at most)")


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
    o3d.utility.random.seed(RANSAC_SEED)
    _, inliers = cloud.segment_plane(params.inlier_m, 3, params.iterations)
    plane = _fitted(np.asarray(cloud.points)[inliers])
    tilt = np.arccos(np.clip(plane.normal[2], -1.0, 1.0))
    if tilt > params.max_tilt_rad:
        raise BadFrame(f"no table in view: the largest plane is tilted {np.degrees(tilt):.0f} deg from horizontal")
    return plane


@dataclass(frozen=True, eq=False)
class Table:
    """The table as found in a frame, with what that frame showed of it, to tell whether a later
    frame still shows the same table."""

    plane: Plane
    seen: Plane  # least squares through the frame's points within inlier_m of the plane
    share: float  # of the frame's points within inlier_m of the plane


def table_in(points_m: np.ndarray, params: PlaneParams = PlaneParams(),
             known: Table | None = None) -> tuple[Table, bool]:
    """The table in a world-frame cloud, and whether it is ``known`` (a table found in an earlier
    frame of the same camera), kept because this frame still shows it as it was; else found afresh
    (``find_table``), ``BadFrame`` when there is none."""
    if known is not None:
        seen = _seen(known.plane, points_m, params)
        if seen is not None and _same_table(known, *seen, params):
            return known, True
    plane = find_table(points_m, params)
    seen = _seen(plane, points_m, params)
    return Table(plane, plane, 0.0) if seen is None else Table(plane, seen[0], seen[2]), False


def _seen(plane: Plane, points_m: np.ndarray, params: PlaneParams) -> tuple[Plane, np.ndarray, float] | None:
    """The least-squares plane through the points on ``plane``, their centre and their share; None
    for fewer than 3. Of a large cloud, every k-th point only (the same k for the same number of
    points): SEEN_POINTS measure it as well as all of them."""
    points_m = points_m[::max(1, len(points_m) // SEEN_POINTS)]
    on = points_m[np.abs(plane.heights_m(points_m)) < params.inlier_m]
    if len(on) < 3:
        return None
    centre = np.einsum("ij->j", on) / len(on)  # faster than mean(axis=0) across 3 columns
    return _fitted(on, centre), centre, len(on) / len(points_m)


def _same_table(known: Table, seen: Plane, centre_m: np.ndarray, share: float, params: PlaneParams) -> bool:
    """Whether a frame's points on the known table (``seen`` through them, about ``centre_m``, a
    ``share`` of the frame's) show it as the frame it was found in did."""
    tilt = np.arccos(np.clip(seen.normal @ known.seen.normal, -1.0, 1.0))
    shift = abs(known.seen.heights_m(centre_m))
    return bool(share >= params.keep_share * known.share and tilt <= params.keep_tilt_rad
                and shift <= params.keep_shift_m)


def standing_on(plane: Plane, points_m: np.ndarray, params: PlaneParams = PlaneParams()) -> np.ndarray:
    """Boolean mask (N,) of the points above the plane by more than the margin and below the cap."""
    heights = plane.heights_m(points_m)
    return (heights > params.margin_m) & (heights < params.height_cap_m)


def _fitted(points_m: np.ndarray, centre: np.ndarray | None = None) -> Plane:
    """The least-squares plane through RANSAC's inliers (``centre``: their mean, when known): RANSAC's
    own plane passes through three noisy points, which tilts it by millimetres across the table."""
    centre = points_m.mean(axis=0) if centre is None else centre
    centred = points_m - centre
    normal = np.linalg.eigh(centred.T @ centred)[1][:, 0]  # the scatter's least direction
    normal = normal if normal[2] > 0 else -normal
    return Plane(normal, -float(normal @ centre))
