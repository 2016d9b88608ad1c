"""Frames for perception, rendered by the camera's own mirror from the camera's default pose, with
or without the camera's depth noise, and the robot filter they are judged with."""

import numpy as np
import pytest

from ait.model_library import IDENTITY, load_scene
from ait.pinhole import Intrinsics
from ait.robot.description import load_description
from services.camera.mirror import OPEN_HAND, HandAngles, Mirror, ObjectPose
from services.camera.noise import DepthNoise, noisy_depth
from services.camera.optics import camera2world_from_look_at
from services.camera.service import CameraParams
from services.perception.cloud import DepthFrame
from services.perception.self_filter import RobotFilter, robot_joint_angles

DESCRIPTION = load_description()
NEUTRAL_RAD = DESCRIPTION.arm.neutral_rad
TABLE = ObjectPose("table", "table", (0.6, -0.25, -0.02), IDENTITY)
CUBE_75MM_HALF_M = 0.0375


def cube(name: str, x: float, y: float) -> ObjectPose:
    return ObjectPose(name, "cube_75mm", (x, y, CUBE_75MM_HALF_M), IDENTITY)


def arat_scene() -> list[ObjectPose]:
    """The ARAT 7.5 cm cube scene: the table, the release platform and the cube."""
    scene = load_scene("arat_cube_75mm")
    return [ObjectPose(p.name, p.type_name, p.position_m, p.orientation) for p in scene.instances]


def joint_angles(arm_rad=NEUTRAL_RAD, hand: HandAngles = OPEN_HAND) -> dict[str, float]:
    return robot_joint_angles(arm_rad, hand.spread_rad, hand.inner_rad, hand.outer_rad)


class Camera:
    """The camera's mirror at the camera's default pose and size."""

    def __init__(self, width: int = 320, height: int = 240):
        p = CameraParams()
        self.intrinsics = Intrinsics.from_fov(width, height, p.vertical_fov_rad)
        self.camera2world = camera2world_from_look_at(np.array(p.camera_position_m), np.array(p.look_at_m))
        self.mirror = Mirror(self.intrinsics, self.camera2world, p.near_clip_m, p.far_clip_m)
        self.rng = np.random.default_rng(7)

    def frame(self, objects, arm_rad=NEUTRAL_RAD, hand: HandAngles = OPEN_HAND, noise: bool = True) -> DepthFrame:
        self.mirror.pose_objects(objects)
        self.mirror.pose_robot(arm_rad, hand)
        depth_m = self.mirror.render().depth_m
        if noise:
            depth_m = noisy_depth(depth_m, DepthNoise(), self.rng)
        return DepthFrame(depth_m, self.intrinsics, self.camera2world)


@pytest.fixture(scope="package")
def camera():
    camera = Camera()
    yield camera
    camera.mirror.close()


@pytest.fixture(scope="package")
def robot_filter() -> RobotFilter:
    return RobotFilter(DESCRIPTION)
