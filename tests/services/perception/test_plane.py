"""The table is found with the arm in view and over it, and a view without a table is refused."""

import numpy as np
import pytest

from services.perception.cloud import BadFrame, points_from_depth
from services.perception.plane import Plane, find_table, standing_on, table_in
from tests.fixtures.ik import grasp_ik, palm_down_at
from tests.services.perception.conftest import DESCRIPTION, NEUTRAL_RAD, arat_scene

HAND_OVER_TABLE_RAD = grasp_ik(DESCRIPTION, palm_down_at([0.45, -0.2, 0.05]), NEUTRAL_RAD)


@pytest.mark.parametrize("arm_rad", [NEUTRAL_RAD, HAND_OVER_TABLE_RAD], ids=["neutral", "hand_over_table"])
@pytest.mark.parametrize("noise", [False, True])
def test_the_table_is_found_with_the_arm_in_view(camera, arm_rad, noise):
    frame = camera.frame(arat_scene(), arm_rad, noise=noise)
    table = find_table(points_from_depth(frame.depth_m, frame.intrinsics, frame.camera2world)[0])
    assert np.degrees(np.arccos(table.normal[2])) < 0.3
    assert abs(table.offset_m) < 0.003


def test_a_view_without_a_table_is_refused():
    rng = np.random.default_rng(0)
    wall = np.column_stack([np.full(5000, 1.0), rng.uniform(-1, 1, 5000), rng.uniform(0, 1, 5000)])
    with pytest.raises(BadFrame, match="no table in view: the largest plane is tilted 90 deg"):
        find_table(wall)
    with pytest.raises(BadFrame, match="too few points"):
        find_table(wall[:2])


def test_what_stands_on_the_table_is_above_the_margin_and_below_the_cap():
    heights = np.array([-0.05, 0.0, 0.005, 0.02, 0.3, 0.8])
    points = np.column_stack([np.zeros(6), np.zeros(6), heights + 0.1])
    assert standing_on(Plane(np.array([0.0, 0.0, 1.0]), -0.1), points).tolist() == [
        False, False, False, True, True, False]


def cloud(frame) -> np.ndarray:
    return points_from_depth(frame.depth_m, frame.intrinsics, frame.camera2world)[0]


def turned_about_x(points_m: np.ndarray, angle_rad: float, about_m) -> np.ndarray:
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return (points_m - about_m) @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]]).T + about_m


def test_a_table_found_once_is_kept_while_the_frames_show_it_as_it_was(camera):
    first, kept = table_in(cloud(camera.frame(arat_scene())))
    assert not kept and first.plane == first.plane
    assert 0.5 < first.share < 0.8 and np.degrees(np.arccos(first.seen.normal @ first.plane.normal)) < 0.1
    for _ in range(3):  # other frames, other noise
        table, kept = table_in(cloud(camera.frame(arat_scene())), known=first)
        assert kept and table is first


@pytest.mark.parametrize("change", ["raised 5 mm", "tilted 0.5 deg", "half hidden"])
def test_a_table_moved_tilted_or_hidden_is_found_afresh(camera, change):
    points = cloud(camera.frame(arat_scene()))
    known, _ = table_in(points)
    points = cloud(camera.frame(arat_scene()))
    if change == "raised 5 mm":
        points = points + (0.0, 0.0, 0.005)
    elif change == "tilted 0.5 deg":
        points = turned_about_x(points, np.radians(0.5), np.median(points, axis=0))
    else:
        points = points[(points[:, 1] > -0.25) | (points[:, 2] > 0.01)]
    table, kept = table_in(points, known=known)
    assert not kept and table is not known
    if change == "raised 5 mm":
        assert table.plane.offset_m == pytest.approx(known.plane.offset_m - 0.005, abs=0.0015)
    if change == "tilted 0.5 deg":
        assert np.degrees(np.arccos(table.plane.normal @ known.plane.normal)) > 0.25  # RANSAC's clipped band
    assert table_in(points, known=table)[1], "the table found afresh is kept in its turn"


def test_a_known_table_with_no_points_on_it_is_found_afresh_or_refused(camera):
    known, _ = table_in(cloud(camera.frame(arat_scene())))
    rng = np.random.default_rng(0)
    wall = np.column_stack([np.full(5000, 1.0), rng.uniform(-1, 1, 5000), rng.uniform(0.5, 1, 5000)])
    with pytest.raises(BadFrame, match="no table in view"):
        table_in(wall, known=known)
