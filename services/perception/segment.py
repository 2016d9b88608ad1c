"""The points left on the table grouped into object candidates by DBSCAN (open3d).

DBSCAN's radius sits below the gap between the closest objects to be told apart (two 7.5 cm
blocks 10 cm apart leave 2.5 cm) and above the spacing of the camera's points (about 5 mm at
1.5 m, 320x240); what the sensor's noise and the robot filter's leftovers scatter stays in clusters
too small to keep.
"""

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from ait.runtime.params import param
from services.perception.plane import Plane


@dataclass(frozen=True)
class SegmentParams:
    radius_m: float = param(0.015, "DBSCAN's neighbourhood radius")
    min_neighbours: int = param(6, "DBSCAN's core points have this many neighbours: a surface, not noise")
    min_points: int = param(12, "smaller clusters are not objects (a 2.5 cm cube at 320x240 gives 17 to 40)")
    outlier_fraction: float = param(0.02, "trimmed from each end of the extent: flying and noisy points")


@dataclass(frozen=True, eq=False)
class Candidate:
    """Something standing on the table. The box is the trimmed extent along the world axes; its
    centre, not the points' mean, locates the object: the camera sees the sides that face it, which
    pull the mean toward the camera by a centimetre, while the top, seen from above, spans the
    whole footprint."""

    points_m: np.ndarray  # (N, 3) world frame
    box_min_m: np.ndarray  # (3,)
    box_max_m: np.ndarray  # (3,)
    height_m: float  # of its top above the table

    @property
    def centre_m(self) -> np.ndarray:
        return (self.box_min_m + self.box_max_m) / 2


def candidates(points_m: np.ndarray, table: Plane, params: SegmentParams = SegmentParams()) -> list[Candidate]:
    """The clusters of ``points_m`` (what stands on ``table``) with at least ``min_points``, largest first."""
    if len(points_m) == 0:
        return []
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points_m))
    labels = np.asarray(cloud.cluster_dbscan(params.radius_m, params.min_neighbours))
    sizes = np.bincount(labels[labels >= 0])
    kept = [label for label in np.argsort(-sizes) if sizes[label] >= params.min_points]
    return [_candidate(points_m[labels == label], table, params.outlier_fraction) for label in kept]


def _candidate(points_m: np.ndarray, table: Plane, outlier_fraction: float) -> Candidate:
    low, high = np.quantile(points_m, [outlier_fraction, 1 - outlier_fraction], axis=0)
    height = float(np.quantile(table.heights_m(points_m), 1 - outlier_fraction))
    return Candidate(points_m, low, high, height)
