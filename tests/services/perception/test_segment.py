"""Clusters become candidates, small ones are dropped, and the box and height describe the object."""

import numpy as np
import open3d as o3d
import pytest

from services.perception.plane import Plane
from services.perception.segment import candidates, dbscan_labels

TABLE_PLANE = Plane(np.array([0.0, 0.0, 1.0]), 0.0)


def grid_box(centre_xy, size_m, spacing_m=0.005) -> np.ndarray:
    """The top and one side of a box standing on z = 0, sampled on a grid."""
    half, steps = size_m / 2, np.arange(-size_m / 2, size_m / 2 + 1e-9, spacing_m)
    u, v = np.meshgrid(steps, steps)
    top = np.column_stack([u.ravel(), v.ravel(), np.full(u.size, size_m)])
    side = np.column_stack([np.full(u.size, -half), u.ravel(), v.ravel() + half])
    return np.vstack([top, side]) + (*centre_xy, 0.0)


def test_two_boxes_give_two_candidates_and_a_speck_none():
    speck = np.array([[0.8, 0.0, 0.02], [0.801, 0.0, 0.02], [0.8, 0.001, 0.02]])
    found = candidates(np.vstack([grid_box((0.5, 0.05), 0.075), grid_box((0.5, -0.05), 0.05), speck]), TABLE_PLANE)
    assert len(found) == 2
    big, small = found
    assert big.centre_m[:2] == pytest.approx((0.5, 0.05), abs=0.002), "the side does not pull the centre"
    assert small.centre_m[:2] == pytest.approx((0.5, -0.05), abs=0.002)
    assert (big.height_m, small.height_m) == pytest.approx((0.075, 0.05), abs=0.001)
    assert big.box_max_m - big.box_min_m == pytest.approx((0.075, 0.075, 0.075), abs=0.005)


def test_nothing_gives_no_candidates():
    assert candidates(np.empty((0, 3)), TABLE_PLANE) == []


@pytest.mark.parametrize("seed", range(2))
def test_dbscan_labels_every_point_as_open3d_does(seed):
    rng = np.random.default_rng(seed)
    for _ in range(15):
        flat = rng.choice([0.05, 1.0])  # a surface or a volume
        points = rng.uniform(0.0, rng.uniform(0.02, 0.3), (rng.integers(1, 1000), 3)) * (1.0, 1.0, flat)
        expected = np.asarray(o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points)).cluster_dbscan(0.015, 6))
        assert (dbscan_labels(points, 0.015, 6) == expected).all()


def test_dbscan_of_two_boxes_and_a_speck():
    boxes = np.vstack([grid_box((0.5, 0.05), 0.075), grid_box((0.5, -0.05), 0.05)])
    labels = dbscan_labels(np.vstack([boxes, [[0.2, 0.2, 0.01]]]), 0.015, 6)
    assert set(labels[:len(grid_box((0.5, 0.05), 0.075))]) == {0} and set(labels[len(boxes) - 1:-1]) == {1}
    assert labels[-1] == -1
    assert dbscan_labels(np.empty((0, 3)), 0.015, 6).tolist() == []
