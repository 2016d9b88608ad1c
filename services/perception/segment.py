"""The points left on the table grouped into object candidates by DBSCAN.

DBSCAN's radius sits below the gap between the closest objects to be told apart (two 7.5 cm
blocks 10 cm apart leave 2.5 cm) and above the spacing of the camera's points (about 5 mm at
1.5 m, 320x240); what the sensor's noise and the robot filter's leftovers scatter stays in clusters
too small to keep.

DBSCAN is open3d's (``PointCloud.cluster_dbscan``), label for label, on a scipy KD-tree's pairs
within the radius and the connected components of the core points: half the time, since open3d
keeps every point's neighbour list and walks it in sets.
"""

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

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
    labels = dbscan_labels(points_m, params.radius_m, params.min_neighbours)
    sizes = np.bincount(labels[labels >= 0])
    kept = [label for label in np.argsort(-sizes) if sizes[label] >= params.min_points]
    return [_candidate(points_m[labels == label], table, params.outlier_fraction) for label in kept]


def dbscan_labels(points_m: np.ndarray, radius_m: float, min_points: int) -> np.ndarray:
    """DBSCAN's cluster of each point (N,), -1 for noise, as open3d's ``cluster_dbscan`` numbers
    them: a core point has ``min_points`` within ``radius_m``, itself included; a cluster is a
    connected group of core points (each within the radius of the next) and the other points within
    the radius of one of them; clusters are numbered in the order of their first core point, and a
    point at the edge of two clusters is the first's."""
    n = len(points_m)
    pairs = cKDTree(points_m, balanced_tree=False, compact_nodes=False).query_pairs(radius_m, output_type="ndarray")
    a, b = pairs[:, 0], pairs[:, 1]
    core = 1 + np.bincount(pairs.ravel(), minlength=n) >= min_points
    core_a, core_b = core[a], core[b]
    both = core_a & core_b
    graph = csr_matrix((np.ones(int(both.sum()), np.int8), (a[both], b[both])), shape=(n, n))
    _, component = connected_components(graph, directed=True, connection="weak")
    cores = np.flatnonzero(core)
    found, first = np.unique(component[cores], return_index=True)
    number = np.empty(n, int)
    number[found[np.argsort(first)]] = np.arange(len(found))
    labels = np.full(n, -1)
    labels[cores] = number[component[cores]]
    edge = core_a ^ core_b  # a core point and one that is not
    border, of_core = np.where(core_a[edge], b[edge], a[edge]), np.where(core_a[edge], a[edge], b[edge])
    none = np.iinfo(labels.dtype).max
    nearest = np.full(n, none)
    np.minimum.at(nearest, border, labels[of_core])
    labels[nearest < none] = nearest[nearest < none]
    return labels


def _candidate(points_m: np.ndarray, table: Plane, outlier_fraction: float) -> Candidate:
    low, high = np.quantile(points_m, [outlier_fraction, 1 - outlier_fraction], axis=0)
    height = float(np.quantile(table.heights_m(points_m), 1 - outlier_fraction))
    return Candidate(points_m, low, high, height)
