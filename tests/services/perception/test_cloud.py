"""Frames decoded from CAMERA_RGBD's fields, refused with reasons, and back-projected onto the world."""

import numpy as np
import pytest

from ait import msgs
from ait.pinhole import Intrinsics
from services.camera.service import frame_message
from services.perception.cloud import BadFrame, decode_frame, points_from_depth, world_rays
from tests.services.perception.conftest import TABLE, joint_angles


def fields(msg) -> dict:
    names = ("width", "height", "fx", "fy", "cx", "cy", "position", "orientation", "depth_scale", "depth",
             "depth_encoding")
    return {name: getattr(msg, name) for name in names}


def test_a_camera_message_decodes_to_its_depth_and_pose(camera):
    depth_m = np.zeros((camera.intrinsics.height, camera.intrinsics.width))
    depth_m[10, 20], depth_m[-1, -1] = 1.2345, 0.6
    msg = frame_message(0, camera.intrinsics, camera.camera2world, depth_m, np.zeros((*depth_m.shape, 3), np.uint8))
    frame = decode_frame(**fields(msg))
    assert frame.intrinsics == camera.intrinsics
    assert frame.camera2world == pytest.approx(camera.camera2world)
    assert frame.depth_m == pytest.approx(np.round(depth_m, 3))


def test_a_pixel_back_projects_along_its_ray_and_zeros_are_skipped():
    intrinsics = Intrinsics(4, 3, fx=100.0, fy=200.0, cx=1.5, cy=1.0)
    depth_m = np.zeros((3, 4))
    depth_m[2, 3] = 2.0
    camera2world = np.eye(4)
    camera2world[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  # looking along world x, rows downward
    camera2world[:3, 3] = (1.0, 2.0, 3.0)
    points, pixels = points_from_depth(depth_m, intrinsics, camera2world)
    in_camera = np.array([(3 - 1.5) * 2.0 / 100.0, (2 - 1.0) * 2.0 / 200.0, 2.0])
    assert pixels.tolist() == [2 * 4 + 3]
    assert points[0] == pytest.approx(camera2world[:3, :3] @ in_camera + (1.0, 2.0, 3.0))


def test_the_rays_are_kept_per_camera_and_a_new_pose_or_intrinsics_gets_its_own():
    intrinsics = Intrinsics(4, 3, fx=100.0, fy=200.0, cx=1.5, cy=1.0)
    turned = np.eye(4)
    turned[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
    rays = world_rays(intrinsics, turned)
    assert world_rays(intrinsics, turned.copy()) is rays, "the same camera: the rays kept"
    moved = turned.copy()
    moved[:3, 3] = (1.0, 2.0, 3.0)
    assert world_rays(intrinsics, moved) is rays, "a ray does not depend on where the camera is"
    assert not rays.flags.writeable
    rows, cols = np.divmod(np.arange(12), 4)
    in_camera = np.column_stack([(cols - 1.5) / 100.0, (rows - 1.0) / 200.0, np.ones(12)])
    assert rays == pytest.approx(in_camera @ turned[:3, :3].T)
    assert world_rays(intrinsics, np.eye(4)) == pytest.approx(in_camera), "another orientation, other rays"
    wider = Intrinsics(4, 3, fx=50.0, fy=200.0, cx=1.5, cy=1.0)
    assert world_rays(wider, turned)[:, 1] == pytest.approx(-(cols - 1.5) / 50.0), "other intrinsics, other rays"
    depth_m = np.zeros((3, 4))
    depth_m[1, 2] = 2.0
    points, _ = points_from_depth(depth_m, intrinsics, moved)
    assert points[0] == pytest.approx(moved[:3, 3] + 2.0 * rays[6])


@pytest.mark.parametrize("noise, tolerance_m", [(False, 0.003), (True, 0.015)])
def test_the_table_back_projects_onto_z_0(camera, robot_filter, noise, tolerance_m):
    frame = camera.frame([TABLE], noise=noise)
    points, _ = points_from_depth(frame.depth_m, frame.intrinsics, frame.camera2world)
    over_top = (points[:, 0] > 0.22) & (points[:, 0] < 0.98) & (points[:, 1] > -0.88) & (points[:, 1] < 0.38)
    table = points[over_top & ~robot_filter.robot_points(points, joint_angles())]  # not its sides, not the robot
    assert len(table) > 0.3 * frame.depth_m.size
    assert abs(np.median(table[:, 2])) < 0.002
    assert np.quantile(np.abs(table[:, 2]), 0.999) < tolerance_m


def good_fields() -> dict:
    return dict(width=4, height=3, fx=100.0, fy=100.0, cx=1.5, cy=1.0, position=(0.0, 0.0, 1.0),
                orientation=(1.0, 0.0, 0.0, 0.0), depth_scale=0.001,
                depth=np.full(12, 1000, "<u2").tobytes())


@pytest.mark.parametrize("change, reason", [
    (dict(depth=b"\x00" * 23), "depth has 23 bytes; a 4x3 uint16 image has 24"),
    (dict(depth=b"\x00" * 24), "no reading"),
    (dict(depth=b"not deflated", depth_encoding=msgs.camera_rgbd_t.DEPTH_ZLIB), "depth does not inflate"),
    (dict(depth_encoding=7), "unknown depth encoding 7"),
    (dict(fx=float("nan")), "intrinsics"),
    (dict(fy=0.0), "positive focal lengths"),
    (dict(width=0), "image size 0x3"),
    (dict(position=(0.0, float("inf"), 1.0)), "camera pose"),
    (dict(orientation=(0.0, 0.0, 0.0, 0.5)), "not a unit quaternion"),
    (dict(depth_scale=0.0), "depth_scale"),
])
def test_bad_frames_are_refused_with_their_reason(change, reason):
    decode_frame(**good_fields())
    with pytest.raises(BadFrame) as refused:
        decode_frame(**(good_fields() | change))
    assert reason in refused.value.reason
