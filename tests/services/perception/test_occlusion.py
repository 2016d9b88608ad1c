"""What a frame shows: objects in front of a wall are seen, behind it, partly hidden, outside the
picture or without readings are not; a cube with the hand between it and the camera is hidden,
without the hand seen."""

import numpy as np
import pytest

from ait.pinhole import Intrinsics
from services.perception.cloud import DepthFrame
from services.perception.occlusion import seen_in
from tests.fixtures.ik import grasp_ik, palm_down_at
from tests.services.perception.conftest import CUBE_75MM_HALF_M, DESCRIPTION, NEUTRAL_RAD, TABLE, cube

IN_FRONT_M = 0.1
RADIUS_M = 0.05  # 1 px about the point at 1 m in the wall's picture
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
    ((1.0, 0.0, 1.0), False),  # at the picture's right edge: the object would be cut
])
def test_an_object_is_seen_only_in_the_picture_and_not_behind_what_is_nearer(point, seen):
    assert seen_in(wall_frame(), np.array([point]), IN_FRONT_M, RADIUS_M).tolist() == [seen]


def test_an_object_a_third_hidden_is_hidden():
    frame = wall_frame()
    frame.depth_m[14, 24:30] = 0.5  # the top row of the 3 x 3 pixels about (0.3, 0, 1)
    assert seen_in(frame, np.array([[0.3, 0.0, 0.95]]), IN_FRONT_M, RADIUS_M).tolist() == [False]
    assert seen_in(frame, np.array([[0.3, 0.1, 0.95]]), IN_FRONT_M, RADIUS_M).tolist() == [True], "2 px lower"


def test_no_points_no_answers():
    assert seen_in(wall_frame(), np.zeros((0, 3)), IN_FRONT_M, RADIUS_M).shape == (0,)


def test_the_hand_between_the_camera_and_a_cube_hides_it(camera):
    centre = np.array([0.5, 0.1, CUBE_75MM_HALF_M])
    scene = [TABLE, cube("cube", *centre[:2])]
    in_front = centre + 0.35 * (camera.camera2world[:3, 3] - centre)  # a third of the way to the camera
    # the palm there: the grasp frame of a palm-down hand lies below it, between the open fingers
    hand_in_front = grasp_ik(DESCRIPTION, palm_down_at(in_front - [0.0, 0.0, PALM_ABOVE_GRASP_M]), NEUTRAL_RAD)
    assert seen_in(camera.frame(scene), centre[None], IN_FRONT_M, CUBE_75MM_HALF_M).tolist() == [True]
    assert seen_in(camera.frame(scene, hand_in_front), centre[None], IN_FRONT_M, CUBE_75MM_HALF_M).tolist() == [False]
