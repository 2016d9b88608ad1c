"""The table is found with the arm in view and over it, and a view without a table is refused."""

import numpy as np
import pytest

from services.perception.cloud import BadFrame, points_from_depth
from services.perception.plane import Plane, find_table, standing_on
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
