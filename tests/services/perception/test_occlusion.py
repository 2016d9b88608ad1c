"""What a frame shows: points in front of a wall are seen, behind it, outside the picture or without
a reading are not; a cube with the hand between it and the camera is hidden, without the hand seen."""

import numpy as np
import pytest

from ait.services.camera.optics import Intrinsics
from ait.services.perception.cloud import DepthFrame
from ait.services.perception.occlusion import seen_in
from tests.fixtures.ik import grasp_ik, palm_down_at
from tests.services.perception.conftest import CUBE_75MM_HALF_M, DESCRIPTION, NEUTRAL_RAD, TABLE, cube

IN_FRONT_M = 0.1
PALM_ABOVE_GRASP_M = 0.1


def wall_frame(depth_m: float = 1.0) -> DepthFrame:
    """A 40 x 30 camera at the origin looking along +z at a wall ``depth_m`` away, its left half unread."""
    depth = np.full((30, 40), depth_m)
    depth[:, :20] = 0.0
    return DepthFrame(depth, Intrinsics(40, 30, 20.0, 20.0, 19.5, 14.5), np.eye(4))


@pytest.mark.parametrize("point, seen", [
    ((0.3, 0.0, 0.95), True),  # just in front of the wall
    ((0.3, 0.0, 1.05), True),  # within in_front_m behind the surface seen: the object's own far side
    ((0.3, 0.0, 1.5), False),  # behind the wall
    ((0.3, 0.0, -1.0), False),  # behind the camera
    ((5.0, 0.0, 1.0), False),  # right of the picture
    ((-0.3, 0.0, 0.95), False),  # where the image has no reading
])
def test_a_point_is_seen_only_in_the_picture_and_not_behind_what_is_nearer(point, seen):
    assert seen_in(wall_frame(), np.array([point]), IN_FRONT_M).tolist() == [seen]


def test_no_points_no_answers():
    assert seen_in(wall_frame(), np.zeros((0, 3)), IN_FRONT_M).shape == (0,)


def test_the_hand_between_the_camera_and_a_cube_hides_it(camera):
    centre = np.array([0.5, 0.1, CUBE_75MM_HALF_M])
    scene = [TABLE, cube("cube", *centre[:2])]
    in_front = centre + 0.35 * (camera.camera2world[:3, 3] - centre)  # a third of the way to the camera
    # the palm there: the grasp frame of a palm-down hand lies below it, between the open fingers
    hand_in_front = grasp_ik(DESCRIPTION, palm_down_at(in_front - [0.0, 0.0, PALM_ABOVE_GRASP_M]), NEUTRAL_RAD)
    assert seen_in(camera.frame(scene), centre[None], IN_FRONT_M).tolist() == [True]
    assert seen_in(camera.frame(scene, hand_in_front), centre[None], IN_FRONT_M).tolist() == [False]
