"""The camera service in lockstep: valid frames at 10 Hz that show the scene where the emulator has
it, with the depth noise of the model and nothing worse, the same for the same seed."""

import logging

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ait.model_library import IDENTITY, Placement
from ait.pinhole import Intrinsics
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose
from ait.runtime import ParamError
from ait.runtime.host import ServiceHost
from ait.validation import validate
from services.camera import Camera
from services.camera.noise import DepthNoise
from services.camera.optics import camera2world_from_look_at
from services.camera.service import CameraParams, frame_message
from services.emulator.service import EmulatorParams
from tests.services.camera.conftest import CameraRig, sim_truth, wam_state

EMPTY = EmulatorParams(scene="empty", start_pose="neutral")
CUBE_SCENE = EmulatorParams(scene="arat_cube_50mm", start_pose="neutral")
CUBE_SIZE_M = 0.05
NOISE = DepthNoise()
RAY_STRIDE_PX = 3  # tracing every pixel's ray takes a second; every third pixel's is plenty


@pytest.mark.parametrize("width, height, seconds", [(320, 240, 1.0), (640, 480, 0.3)])
def test_frames_come_at_10_hz_valid_and_of_the_size_asked_for(camera_rig, width, height, seconds):
    rig = camera_rig(CameraParams(width_px=width, height_px=height), EMPTY)
    rig.sim.run_for(seconds)
    times = [frame.msg.utime for frame in rig.frames]
    assert len(times) == round(10 * seconds)
    assert set(np.diff(times)) == {100_000}
    for frame in rig.frames:
        validate(frame.msg)
        assert (frame.msg.width, frame.msg.height) == (width, height)
        assert frame.depth_m.shape == (height, width)
        assert frame.rgb.shape == (height, width, 3)
    assert (rig.frames[-1].depth_m > 0).mean() > 0.5, "the table and the arm fill most of the picture"


@pytest.fixture(scope="module")
def cube_scene():
    """The 5 cm ARAT cube on the table, the arm in its neutral pose: the rig and its last frame,
    taken with the state the camera's copy of the scene still has."""
    rig = CameraRig(emulator_params=CUBE_SCENE)
    try:
        rig.sim.run_for(0.3)
        yield rig, rig.frames[-1]
    finally:
        rig.sim.close()


def interior(mask: np.ndarray) -> np.ndarray:
    """The pixels of ``mask`` whose four neighbours are in it too."""
    inner = mask.copy()
    inner[1:] &= mask[:-1]
    inner[:-1] &= mask[1:]
    inner[:, 1:] &= mask[:, :-1]
    inner[:, :-1] &= mask[:, 1:]
    return inner


def noise_bound_m(depth_m: np.ndarray, frame) -> np.ndarray:
    """How far from the truth the sensor's depth can read: a disparity step, half a depth unit and
    four standard deviations of its random error."""
    disparity_step = NOISE.subpixel * depth_m ** 2 / (NOISE.focal_px * NOISE.baseline_m)
    return disparity_step + frame.msg.depth_scale / 2 + 4 * NOISE.sigma_per_m2 * depth_m ** 2


def test_the_table_is_where_the_geometry_puts_it_within_the_noise(cube_scene):
    rig, frame = cube_scene
    mirror = rig.camera.mirror
    bodies, hits = frame.surfaces_seen(mirror.client, RAY_STRIDE_PX)
    table_top = (bodies == mirror.bodies["table"].id) & (np.abs(hits[..., 2]) < 1e-4)
    # away from the edges of what covers the table, where the sensor's shadowing takes pixels out
    seen = interior(table_top)
    assert seen.sum() > 2000, "most of the picture"
    sampled = np.s_[::RAY_STRIDE_PX, ::RAY_STRIDE_PX]
    expected, measured = frame.table_depth_m()[sampled][seen], frame.depth_m[sampled][seen]

    read = measured > 0
    assert 1 - read.mean() < 0.02
    bound = noise_bound_m(expected, frame)
    assert np.all(np.abs(measured - expected)[read] <= bound[read])


def test_a_5cm_cube_shows_at_its_place_and_height(cube_scene):
    rig, frame = cube_scene
    cube = np.array(rig.object_at(frame, "cube_50mm").position)
    table_depth_m = frame.table_depth_m()
    above_table = (frame.depth_m > 0) & (frame.depth_m < table_depth_m - noise_bound_m(table_depth_m, frame))
    points = frame.points()[above_table]
    points = points[np.all(np.abs(points[:, :2] - cube[:2]) < 0.1, axis=1) & (points[:, 2] < 0.2)]  # not the arm
    assert len(points) > 50
    assert np.all(np.abs(points[:, :2] - cube[:2]) < CUBE_SIZE_M / 2 + 0.01), "within its footprint"
    assert points[:, 2].max() < CUBE_SIZE_M + 0.01
    top = points[points[:, 2] > CUBE_SIZE_M - 0.01]
    assert np.median(top[:, 2]) == pytest.approx(CUBE_SIZE_M, abs=0.003)
    assert top[:, :2].mean(axis=0) == pytest.approx(cube[:2], abs=0.01)


def test_the_hand_shows_around_the_grasp_frame(cube_scene):
    rig, frame = cube_scene
    arm_rad = np.array(rig.arm_states[frame.msg.utime].position)
    row, col, grasp_depth_m = frame.project(grasp_pose(load_description(), arm_rad)[:3, 3])
    around = np.s_[row - 4:row + 5, col - 4:col + 5]
    depth_m = frame.depth_m[around]
    closer = (depth_m > 0) & (depth_m < frame.table_depth_m()[around] - 0.1)
    assert closer.mean() > 0.25
    assert depth_m[closer].min() == pytest.approx(grasp_depth_m, abs=0.15), "the hand, not the arm"


def run_camera_alone(seed: int) -> tuple[CameraRig, list[bytes]]:
    """The camera fed one arm state and the cube scene for two frames: its frames and every payload
    on the bus."""
    rig = CameraRig(seed=seed)
    payloads = []
    rig.sim.tap(".*", lambda channel, data, now: payloads.append(data))
    rig.sim.publish("ARM_STATE", wam_state())
    rig.sim.publish("SIM_TRUTH", sim_truth())
    rig.sim.run_for(0.2)
    rig.sim.close()
    return rig, payloads


def test_the_same_seed_gives_the_same_frames_and_another_seed_other_noise():
    first, first_payloads = run_camera_alone(seed=5)
    _, again_payloads = run_camera_alone(seed=5)
    other, _ = run_camera_alone(seed=6)
    assert first_payloads == again_payloads, "frames and heartbeats alike"
    assert len(first.frames) == len(other.frames) == 2
    for frame, other_frame in zip(first.frames, other.frames):
        assert frame.msg.color == other_frame.msg.color
        assert frame.msg.depth != other_frame.msg.depth


def test_nothing_is_published_before_the_arm_and_the_scene_are_known(camera_rig):
    rig = camera_rig()
    rig.sim.run_for(0.3)
    rig.sim.publish("ARM_STATE", wam_state())
    rig.sim.run_for(0.3)
    assert rig.frames == []
    assert rig.camera.ctx.metrics["waiting_for_scene"] == 1.0
    rig.sim.publish("SIM_TRUTH", sim_truth())
    rig.sim.run_for(0.1)
    assert len(rig.frames) == 1
    assert rig.camera.ctx.metrics["waiting_for_scene"] == 0.0


def test_an_unknown_object_type_is_logged_once_counted_and_the_rest_is_shown(camera_rig, caplog):
    rig = camera_rig(CameraParams(depth_noise=False))
    rig.sim.publish("ARM_STATE", wam_state())
    rig.sim.publish("SIM_TRUTH", sim_truth(extra=(Placement("mystery", "no_such_type", (0.6, -0.2, 0.05), IDENTITY),)))
    with caplog.at_level(logging.WARNING, logger="ait.camera"):
        rig.sim.run_for(0.3)
    assert len(rig.frames) == 3
    [warning] = [record.getMessage() for record in caplog.records if "mystery" in record.getMessage()]
    assert "no_such_type" in warning
    metrics = rig.camera.ctx.metrics
    assert (metrics["objects"], metrics["objects_refused"]) == (3, 1)

    frame = rig.frames[-1]
    row, col, depth_m = frame.project((0.5, 0.1, CUBE_SIZE_M))  # the middle of the cube's top
    assert frame.depth_m[row, col] == pytest.approx(depth_m, abs=0.005)

    rig.sim.publish("SIM_TRUTH", sim_truth())
    rig.sim.run_for(0.1)
    assert metrics["objects_refused"] == 0


@pytest.mark.parametrize("values, reason", [
    (dict(width_px=640, height_px=240), "width_px: 640x240 is not an image size the camera has; use 320x240 or "
                                        "640x480"),
    (dict(near_clip_m=5.0), "near_clip_m: must satisfy 0 < near_clip_m < far_clip_m"),
    (dict(look_at_m=CameraParams().camera_position_m), "look_at_m: is the camera position itself"),
    (dict(camera_position_m=(6.0, 8.0, 1.0)), "camera_position_m: is 10.0 m from the arm's base; the contract's "
                                              "scene ends at 10 m"),
])
def test_parameters_the_camera_cannot_work_with_are_refused(values, reason):
    with pytest.raises(ParamError, match=reason):
        CameraParams(**values)


def test_a_frame_carries_the_pose_of_the_camera_that_took_it():
    intrinsics = Intrinsics.from_fov(32, 24, 0.75)
    depth_m, rgb = np.ones((24, 32)), np.zeros((24, 32, 3), np.uint8)
    for position, target in (((-0.25, -0.25, 1.2), (0.5, -0.3, 0.0)), ((0.0, 1.0, 1.5), (0.5, 0.0, 0.0)),
                             ((-0.25, -0.25, 1.2), (0.5, -0.3, 0.0))):
        camera2world = camera2world_from_look_at(np.array(position), np.array(target))
        frame = frame_message(0, intrinsics, camera2world, depth_m, rgb)
        assert frame.position == list(position)
        assert frame.orientation == Rotation.from_matrix(camera2world[:3, :3]).as_quat().tolist()


def test_in_real_time_the_heartbeat_carries_the_time_each_stage_of_a_frame_took():
    host = ServiceHost(Camera, CameraParams(), publish_bytes=lambda channel, data: None,
                       rng=np.random.default_rng(0), pid=0, measure_wall_time=True)
    host.start(0)
    host.deliver("ARM_STATE", wam_state().encode(), 0)
    host.deliver("SIM_TRUTH", sim_truth().encode(), 0)
    render = next(timer for timer in host.timers if timer.name == "render")
    render.fire(0, 0.1, 0.0)
    host.stop(0)
    metrics = host.ctx.metrics
    assert metrics["frames"] == 1
    assert 0 < metrics["render_ms"] < metrics["total_ms"]
    assert 0 < metrics["noise_ms"] < metrics["total_ms"]
    assert host.handler_errors == 0
