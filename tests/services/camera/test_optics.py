"""The camera's matrices agree with the pinhole model: PyBullet renders a point where the
intrinsics and the pose say it projects, at the depth the geometry gives."""

import math

import numpy as np
import pybullet
import pytest
from pybullet_utils.bullet_client import BulletClient

from ait.pinhole import Intrinsics
from services.camera.optics import (
    camera2world_from_look_at,
    depth_from_buffer,
    image_window,
    opengl_projection_matrix,
    opengl_view_matrix,
)

NEAR, FAR = 0.1, 5.0
RADIUS = 0.01
SMALL = Intrinsics(100, 80, 50.0, 50.0, 49.5, 39.5)
WORLD2CAMERA = np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1], [0, 0, 0, 1]])  # the world 1 m ahead


def test_look_at_gives_an_optical_frame_with_rows_running_down():
    pose = camera2world_from_look_at(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 1.0]))
    np.testing.assert_allclose(pose[:3, 2], [1, 0, 0])  # z forward
    np.testing.assert_allclose(pose[:3, 1], [0, 0, -1])  # y down
    np.testing.assert_allclose(pose[:3, 0], [0, -1, 0])  # x right (looking along +x, right is -y)
    with pytest.raises(ValueError, match="straight along world_up"):
        camera2world_from_look_at(np.zeros(3), np.array([0.0, 0.0, 1.0]))


def _render(client, intrinsics, camera2world):
    _, _, _, depth, segmentation = client.getCameraImage(
        intrinsics.width, intrinsics.height, opengl_view_matrix(camera2world),
        opengl_projection_matrix(intrinsics, NEAR, FAR), renderer=pybullet.ER_TINY_RENDERER)
    shape = (intrinsics.height, intrinsics.width)
    return depth_from_buffer(np.reshape(depth, shape), NEAR, FAR), np.reshape(segmentation, shape)


def test_a_rendered_point_lands_where_the_pinhole_model_projects_it():
    client = BulletClient(pybullet.DIRECT)
    try:
        client.createMultiBody(0, client.createCollisionShape(pybullet.GEOM_PLANE),
                               client.createVisualShape(pybullet.GEOM_PLANE))
        point = np.array([0.6, -0.25, 0.03])
        sphere = client.createMultiBody(0, -1, client.createVisualShape(pybullet.GEOM_SPHERE, radius=RADIUS),
                                        basePosition=point.tolist())
        intrinsics = Intrinsics.from_fov(320, 240, math.radians(45))
        camera2world = camera2world_from_look_at(np.array([-0.1, -0.2, 0.9]), np.array([0.55, -0.2, 0.0]))
        depth, segmentation = _render(client, intrinsics, camera2world)
    finally:
        client.disconnect()

    in_camera = np.linalg.inv(camera2world) @ np.append(point, 1.0)
    u = intrinsics.fx * in_camera[0] / in_camera[2] + intrinsics.cx
    v = intrinsics.fy * in_camera[1] / in_camera[2] + intrinsics.cy
    rows, cols = np.nonzero(segmentation == sphere)
    assert (cols.mean(), rows.mean()) == pytest.approx((u, v), abs=1.0)  # a few pixels wide
    # the nearest surface of the sphere is its radius closer than its centre, give or take
    assert depth[round(v), round(u)] == pytest.approx(in_camera[2] - RADIUS, abs=0.003)

    # the floor (z = 0) everywhere it is seen: where each pixel's ray meets the plane
    rows, cols = np.nonzero(segmentation == 0)
    rays = camera2world[:3, :3] @ np.stack([(cols - intrinsics.cx) / intrinsics.fx,
                                            (rows - intrinsics.cy) / intrinsics.fy, np.ones(len(rows))])
    expected = -camera2world[2, 3] / rays[2]
    np.testing.assert_allclose(depth[rows, cols], expected, rtol=2e-3)


def test_the_window_of_boxes_holds_their_corners_pictures_with_the_margin():
    box = [(-0.1, -0.1, 0.0), (0.1, 0.2, 1.0)]  # 1 to 2 m ahead
    # u = 50 x / z + 49.5: 44.5 .. 54.5 at the near face; v: 34.5 .. 49.5; 2 px more each way
    assert image_window(np.array([box]), WORLD2CAMERA, SMALL, 2) == (slice(32, 53), slice(42, 58))
    # a box to the left, at z = 1: u = 24.5 .. 29.5, v = 39.5 .. 44.5
    other = [(-0.5, 0.0, 0.0), (-0.4, 0.1, 0.0)]
    assert image_window(np.array([box, other]), WORLD2CAMERA, SMALL, 0) == (slice(34, 51), slice(24, 56))


def test_the_window_is_clipped_to_the_picture_none_outside_and_all_when_a_box_reaches_behind():
    partly_right = [(0.5, 0.0, 0.0), (2.0, 0.1, 0.0)]  # u = 74.5 .. 149.5, v = 39.5 .. 44.5
    assert image_window(np.array([partly_right]), WORLD2CAMERA, SMALL, 1) == (slice(38, 47), slice(73, 100))
    beside = [(2.0, 0.0, 0.0), (3.0, 0.1, 0.0)]  # u from 149.5: out of the picture
    assert image_window(np.array([beside]), WORLD2CAMERA, SMALL, 1) is None
    assert image_window(np.empty((0, 2, 3)), WORLD2CAMERA, SMALL, 1) is None
    behind = [(-0.1, -0.1, -1.5), (0.1, 0.1, 0.0)]  # from 0.5 m behind the camera
    assert image_window(np.array([behind]), WORLD2CAMERA, SMALL, 1) == (slice(0, 80), slice(0, 100))
