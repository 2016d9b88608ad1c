"""The camera in lockstep, beside the emulator or fed by the test, and what its frames say about
the world: each pixel's ray, the point it sees, the body it sees."""

from dataclasses import dataclass

import numpy as np
import pybullet
import pytest
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.images import decode_color, decode_depth
from ait.model_library import Placement, load_scene
from ait.robot.description import load_description
from ait.runtime import Lockstep
from services.camera import Camera
from services.emulator import Emulator
from services.emulator.service import EmulatorParams

NEUTRAL_RAD = load_description().arm.neutral_rad
RAY_BATCH = 10_000  # PyBullet answers at most 16383 rays at a time


@dataclass
class Frame:
    """A decoded CAMERA_RGBD with its pixels' rays (world frame, unit depth along the optical axis)."""

    msg: msgs.camera_rgbd_t
    depth_m: np.ndarray  # (height, width), 0: no reading
    rgb: np.ndarray  # (height, width, 3)
    rays: np.ndarray  # (height, width, 3): the point seen at depth d is position + d * ray

    @classmethod
    def decode(cls, data: bytes) -> "Frame":
        msg = msgs.camera_rgbd_t.decode(data)
        shape = (msg.height, msg.width)
        depth_m = decode_depth(msg.depth, msg.depth_encoding, msg.width, msg.height) * msg.depth_scale
        rgb = decode_color(msg.color, msg.color_encoding, msg.width, msg.height)
        rows, cols = np.indices(shape)
        in_camera = np.stack([(cols - msg.cx) / msg.fx, (rows - msg.cy) / msg.fy, np.ones(shape)], axis=-1)
        rays = in_camera @ Rotation.from_quat(msg.orientation).as_matrix().T
        return cls(msg, depth_m, rgb, rays)

    @property
    def position(self) -> np.ndarray:
        return np.array(self.msg.position)

    def points(self) -> np.ndarray:
        """(height, width, 3) world points of the depth readings."""
        return self.position + self.depth_m[..., None] * self.rays

    def table_depth_m(self) -> np.ndarray:
        """Depth at which each pixel's ray meets the table's plane z = 0."""
        with np.errstate(divide="ignore"):
            return np.where(self.rays[..., 2] < 0, -self.position[2] / self.rays[..., 2], np.inf)

    def project(self, point) -> tuple[int, int, float]:
        """(row, column) of the pixel that sees a world point, and the point's depth."""
        x, y, z = Rotation.from_quat(self.msg.orientation).inv().apply(np.subtract(point, self.position))
        return round(self.msg.fy * y / z + self.msg.cy), round(self.msg.fx * x / z + self.msg.cx), z

    def surfaces_seen(self, client: int, stride: int) -> tuple[np.ndarray, np.ndarray]:
        """What the ray of every ``stride``-th pixel (rows and columns) hits first in ``client``,
        traced without the renderer: the body id (-1: none) and the point hit (..., 3)."""
        rays = self.rays[::stride, ::stride]
        starts = np.broadcast_to(self.position, rays.shape).reshape(-1, 3)
        ends = starts + 5.0 * rays.reshape(-1, 3)
        hits = [hit for begin in range(0, len(starts), RAY_BATCH)
                for hit in pybullet.rayTestBatch(starts[begin:begin + RAY_BATCH].tolist(),
                                                 ends[begin:begin + RAY_BATCH].tolist(), physicsClientId=client)]
        shape = rays.shape[:2]
        return np.reshape([hit[0] for hit in hits], shape), np.reshape([hit[3] for hit in hits], (*shape, 3))


class CameraRig:
    """The camera in a lockstep, after the emulator when given its params (so that the emulator's
    state precedes each frame), with the frames, arm states and scenes on the bus by time."""

    def __init__(self, camera_params=None, emulator_params: EmulatorParams | None = None, seed: int = 1):
        self.sim = Lockstep(seed=seed)
        if emulator_params is not None:
            self.sim.add(Emulator, emulator_params)
        self.camera: Camera = self.sim.add(Camera, camera_params)
        self.frames: list[Frame] = []
        self.arm_states: dict[int, msgs.wam_state_t] = {}
        self.truths: dict[int, msgs.sim_truth_t] = {}
        self.sim.tap("CAMERA_RGBD", lambda channel, data, now: self.frames.append(Frame.decode(data)))
        self.sim.tap("ARM_STATE", lambda channel, data, now: self.arm_states.update(
            {now: msgs.wam_state_t.decode(data)}))
        self.sim.tap("SIM_TRUTH", lambda channel, data, now: self.truths.update(
            {now: msgs.sim_truth_t.decode(data)}))

    def object_at(self, frame: Frame, name: str) -> msgs.sim_object_t:
        """Where ``name`` was when ``frame`` was taken."""
        return next(o for o in self.truths[frame.msg.utime].objects if o.name == name)


@pytest.fixture
def camera_rig():
    """camera_rig(camera_params=None, emulator_params=None, seed=1) -> CameraRig, closed after the test."""
    rigs = []

    def build(*args, **kwargs) -> CameraRig:
        rigs.append(CameraRig(*args, **kwargs))
        return rigs[-1]

    yield build
    for rig in rigs:
        rig.sim.close()


def wam_state(q=NEUTRAL_RAD) -> msgs.wam_state_t:
    msg = msgs.wam_state_t()
    msg.position = list(map(float, q))
    return msg


def sim_truth(scene: str = "arat_cube_50mm", extra: tuple[Placement, ...] = ()) -> msgs.sim_truth_t:
    """A SIM_TRUTH of the scene's objects at their start poses, and of ``extra``."""
    msg = msgs.sim_truth_t()
    for placement in (*load_scene(scene).instances, *extra):
        obj = msgs.sim_object_t()
        obj.name, obj.type = placement.name, placement.type_name
        obj.position, obj.orientation = list(placement.position_m), list(placement.orientation)
        msg.objects.append(obj)
    msg.num_objects = len(msg.objects)
    return msg
