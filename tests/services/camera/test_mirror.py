"""The camera's copy of the scene follows what it is told: objects appear, move, change type and
vanish as reported, unknown types stay out, and the robot takes the measured angles."""

import math

import numpy as np
import pybullet
import pytest

from ait.model_library import IDENTITY
from ait.model_library.pybullet_builder import object_pose
from ait.pinhole import Intrinsics
from ait.robot.links import ARM_JOINTS, INNER_JOINTS, OUTER_JOINTS, SPREAD_JOINTS
from services.camera.mirror import OPEN_HAND, STILL_TOLERANCE, HandAngles, Mirror, ObjectPose, _rgb
from services.camera.optics import (
    camera2world_from_look_at,
    depth_from_buffer,
    opengl_projection_matrix,
    opengl_view_matrix,
)
from tests.services.camera.conftest import NEUTRAL_RAD

TABLE = ObjectPose("table", "table", (0.6, -0.25, -0.02), IDENTITY)
CUBE = ObjectPose("cube", "cube_50mm", (0.5, 0.1, 0.025), IDENTITY)
MYSTERY = ObjectPose("mystery", "no_such_type", (0.6, -0.2, 0.05), IDENTITY)
QUARTER_TURN = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))


CAMERA2WORLD = camera2world_from_look_at(np.array([-0.25, -0.25, 1.2]), np.array([0.5, -0.3, 0.0]))
INTRINSICS = Intrinsics.from_fov(320, 240, math.radians(43.0))


@pytest.fixture
def mirror():
    mirror = Mirror(INTRINSICS, CAMERA2WORLD, 0.1, 4.0)
    yield mirror
    mirror.close()


def body_count(mirror: Mirror) -> int:
    return pybullet.getNumBodies(physicsClientId=mirror.client)


def test_objects_are_built_moved_rebuilt_and_removed_as_reported(mirror):
    assert mirror.pose_objects([TABLE, CUBE]) == []
    assert {name: body.type for name, body in mirror.bodies.items()} == {"table": "table", "cube": "cube_50mm"}
    cube = mirror.bodies["cube"].id

    mirror.pose_objects([TABLE, CUBE._replace(position_m=(0.4, 0.0, 0.1), orientation=QUARTER_TURN)])
    assert mirror.bodies["cube"].id == cube, "moved, not rebuilt"
    position, orientation = object_pose(mirror.client, cube)
    assert position == pytest.approx((0.4, 0.0, 0.1))
    assert orientation == pytest.approx(QUARTER_TURN)

    mirror.pose_objects([TABLE, CUBE._replace(type="ball_75mm")])
    assert mirror.bodies["cube"].type == "ball_75mm"
    assert body_count(mirror) == 3, "the robot, the table and the ball: the cube's body is gone"

    mirror.pose_objects([TABLE])
    assert list(mirror.bodies) == ["table"]
    assert body_count(mirror) == 2


def test_an_unknown_type_is_refused_once_while_it_is_reported(mirror):
    [refusal] = mirror.pose_objects([TABLE, MYSTERY])
    assert (refusal.name, refusal.type) == ("mystery", "no_such_type")
    assert "no such object" in refusal.reason
    assert mirror.pose_objects([TABLE, MYSTERY]) == [], "not again with every frame"
    assert mirror.refused == {"mystery": "no_such_type"}
    assert list(mirror.bodies) == ["table"]

    assert mirror.pose_objects([TABLE]) == []
    assert mirror.refused == {}
    assert mirror.pose_objects([TABLE, MYSTERY._replace(type="cube_50mm")]) == []
    assert mirror.bodies["mystery"].type == "cube_50mm"


def test_the_robot_takes_the_measured_arm_and_hand_angles(mirror):
    arm = np.linspace(-0.3, 0.3, 7)
    mirror.pose_robot(arm, HandAngles(1.0, (0.5, 0.6, 0.7), (0.2, 0.3, 0.4)))

    def angles(names):
        return [pybullet.getJointState(mirror.robot.body, mirror.robot.joints[name],
                                       physicsClientId=mirror.client)[0] for name in names]

    assert angles(ARM_JOINTS) == pytest.approx(arm)
    assert angles(SPREAD_JOINTS) == pytest.approx([1.0, 1.0])
    assert angles(INNER_JOINTS) == pytest.approx([0.5, 0.6, 0.7])
    assert angles(OUTER_JOINTS) == pytest.approx([0.2, 0.3, 0.4])


def test_where_nothing_is_in_view_the_depth_is_zero(mirror):
    mirror.pose_robot(NEUTRAL_RAD, OPEN_HAND)
    picture = mirror.render()  # no table: only the robot is there to see
    assert picture.depth_m.shape == (240, 320)
    assert (picture.rgb.shape, picture.rgb.dtype) == ((240, 320, 3), np.uint8)
    robot = picture.depth_m > 0
    assert 0.05 < robot.mean() < 0.5
    assert np.all(picture.depth_m[robot] < 2.0), "the robot is within reach of the camera"


def test_what_moves_out_of_view_is_not_drawn():
    # the arm in front of the camera, but 70 degrees off its axis
    aside = camera2world_from_look_at(np.array([-2.0, 0.0, 1.0]), np.array([-1.0, 3.0, 1.0]))
    mirror = Mirror(INTRINSICS, aside, 0.1, 4.0)
    try:
        mirror.pose_robot(NEUTRAL_RAD, OPEN_HAND)
        assert mirror._window(mirror._arm) is None
        assert not mirror.render().depth_m.any()
    finally:
        mirror.close()


def drawn_at_once(mirror: Mirror) -> tuple[np.ndarray, np.ndarray]:
    """Depth and colour of the mirror's scene drawn in one go, everything shown."""
    k = INTRINSICS
    _, _, rgba, buffer, _ = pybullet.getCameraImage(
        k.width, k.height, opengl_view_matrix(CAMERA2WORLD), opengl_projection_matrix(k, 0.1, 4.0),
        renderer=pybullet.ER_TINY_RENDERER, flags=pybullet.ER_NO_SEGMENTATION_MASK, physicsClientId=mirror.client)
    buffer = np.reshape(buffer, (k.height, k.width))
    depth = np.where(buffer < 1.0, depth_from_buffer(buffer, 0.1, 4.0), 0.0)
    return depth, np.reshape(np.asarray(rgba, np.uint8), (k.height, k.width, 4))[:, :, :3]


def test_the_picture_drawn_over_a_background_of_what_stands_still_is_the_one_drawn_at_once(mirror):
    """To the rounding of drawing what moves in a window of the picture: the same pixels show
    something, at depths a few micrometres apart, and a few colours differ by a level."""
    moved = CUBE._replace(position_m=(0.45, -0.1, 0.2), orientation=QUARTER_TURN)
    frames = [[TABLE, CUBE], [TABLE, CUBE], [TABLE, CUBE], [TABLE, moved], [TABLE, moved], [TABLE], [CUBE]]
    for step, objects in enumerate(frames):
        mirror.pose_objects(objects)
        mirror.pose_robot(np.add(NEUTRAL_RAD, 0.05 * step), HandAngles(0.1 * step, (0.3, 0.4, 0.5), (0.1, 0.1, 0.1)))
        picture = mirror.render()
        depth, rgb = drawn_at_once(mirror)
        assert np.array_equal(picture.depth_m > 0, depth > 0), f"frame {step}"
        assert np.abs(picture.depth_m - depth).max() < 1e-5, f"frame {step}"
        colour = np.abs(picture.rgb.astype(int) - rgb)
        assert colour.max() <= 1 and colour.any(axis=-1).sum() <= 10, f"frame {step}"
    assert (picture.depth_m > 0).any() and (depth == 0).any()


def test_the_colours_of_packed_pixels_are_their_first_three_bytes():
    rgba = np.random.default_rng(0).integers(0, 256, (24, 32, 4), dtype=np.uint8)
    rgb = _rgb(rgba.reshape(-1).view(np.uint32).reshape(24, 32))
    assert rgb.flags.c_contiguous
    assert np.array_equal(rgb, rgba[..., :3])


def test_an_object_that_creeps_by_less_than_the_tolerance_stays_where_it_was_drawn(mirror):
    creeping = [CUBE._replace(position_m=(0.5, 0.1 + 0.4 * STILL_TOLERANCE * k, 0.025)) for k in range(4)]
    mirror.pose_objects([TABLE, creeping[0]])
    for cube in creeping[1:3]:  # 0.4 and 0.8 of the tolerance from where it was drawn
        mirror.pose_objects([TABLE, cube])
        assert mirror._still == {"table", "cube"}
        assert object_pose(mirror.client, mirror.bodies["cube"].id)[0] == pytest.approx(CUBE.position_m, abs=1e-7)
    mirror.pose_objects([TABLE, creeping[3]])  # 1.2 of it: moved
    assert mirror._still == {"table"}
    assert object_pose(mirror.client, mirror.bodies["cube"].id)[0] == pytest.approx(creeping[3].position_m, abs=1e-7)
