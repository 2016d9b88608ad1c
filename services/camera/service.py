"""The camera: an RGB-D sensor on the robot's neck, looking down at the table from above and behind
the arm.

In simulation it renders the scene the emulator reports (ARM_STATE, HAND_STATE, SIM_TRUTH) in a copy
of its own and gives the depth a structured-light sensor's noise; a camera driver serving the same
CAMERA_RGBD replaces it on the real rig. Until the arm and the scene have been reported there is
nothing to render: the metric ``waiting_for_scene`` says so.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.images import COLOR_ENCODINGS, DEPTH_ENCODINGS, encode_color, encode_depth
from ait.pinhole import Intrinsics
from ait.runtime import Input, ParamError, Periodic, Service, param
from ait.validation import MAX_SCENE_M, in_scene
from services.camera.mirror import OPEN_HAND, HandAngles, Mirror, ObjectPose
from services.camera.noise import DepthNoise, noisy_depth
from services.camera.optics import camera2world_from_look_at

IMAGE_SIZES_PX = ((320, 240), (640, 480))  # a Kinect's two depth modes
DEPTH_SCALE_M = 0.001  # depth in mm, as a Kinect reports it
MAX_DEPTH_UNITS = np.iinfo(np.uint16).max


@dataclass(frozen=True)
class CameraParams:
    width_px: int = param(320, "image width: 320 (with a height of 240) or 640 (with 480)")
    height_px: int = param(240, "image height: 240 or 480")
    vertical_fov_rad: float = param(0.75, "vertical field of view (a Kinect's: 43 deg)")
    camera_position_m: tuple[float, float, float] = param(
        (-0.25, -0.25, 1.2), "optical centre, world frame: on the neck, above and behind the arm")
    look_at_m: tuple[float, float, float] = param(
        (0.5, -0.3, 0.0), "where the optical axis points; the default frames the workspace x 0.2..0.8, "
                          "y -0.8..0.2 on the table")
    near_clip_m: float = param(0.1, "nothing nearer is rendered")
    far_clip_m: float = param(4.0, "nothing farther is rendered")
    depth_noise: bool = param(True, "give the depth a structured-light sensor's noise; off: exact depth")
    depth_encoding: str = param("zlib", f"how depth travels (lossless): {', '.join(DEPTH_ENCODINGS)}")
    color_encoding: str = param("jpeg", f"how colour travels: {', '.join(COLOR_ENCODINGS)}")
    jpeg_quality: int = param(90, "JPEG quality, 1..95")

    def __post_init__(self):
        if (self.width_px, self.height_px) not in IMAGE_SIZES_PX:
            sizes = " or ".join(f"{w}x{h}" for w, h in IMAGE_SIZES_PX)
            raise ParamError(f"{self.width_px}x{self.height_px} is not an image size the camera has; use {sizes}",
                             "width_px")
        if not 0 < self.vertical_fov_rad < math.pi:
            raise ParamError(f"{self.vertical_fov_rad} is not between 0 and pi", "vertical_fov_rad")
        if not 0 < self.near_clip_m < self.far_clip_m:
            raise ParamError(f"must satisfy 0 < near_clip_m < far_clip_m, got {self.near_clip_m} and "
                             f"{self.far_clip_m}", "near_clip_m")
        if not in_scene(self.camera_position_m):
            raise ParamError(f"is {math.hypot(*self.camera_position_m):.1f} m from the arm's base; the contract's "
                             f"scene ends at {MAX_SCENE_M:g} m", "camera_position_m")
        if np.allclose(self.camera_position_m, self.look_at_m):
            raise ParamError("is the camera position itself; the camera would look nowhere", "look_at_m")
        if self.depth_encoding not in DEPTH_ENCODINGS:
            raise ParamError(f"{self.depth_encoding!r} is not one of {', '.join(DEPTH_ENCODINGS)}", "depth_encoding")
        if self.color_encoding not in COLOR_ENCODINGS:
            raise ParamError(f"{self.color_encoding!r} is not one of {', '.join(COLOR_ENCODINGS)}", "color_encoding")
        if not 1 <= self.jpeg_quality <= 95:
            raise ParamError(f"must be within 1..95, not {self.jpeg_quality}", "jpeg_quality")


class Camera(Service):
    """RGB-D camera on the robot's neck: renders the scene the emulator reports at 10 Hz."""

    name = "camera"
    background = True  # its frames may wait for the user's commands and the arm's control
    Params = CameraParams
    inputs = (
        Input("ARM_STATE", "on_arm_state"),
        Input("HAND_STATE", "on_hand_state"),
        Input("SIM_TRUTH", "on_sim_truth"),
    )
    outputs = ("CAMERA_RGBD",)
    periodic = (Periodic("render", hz=10.0),)

    def start(self, now: int) -> None:
        p = self.params
        self.intrinsics = Intrinsics.from_fov(p.width_px, p.height_px, p.vertical_fov_rad)
        self.camera2world = camera2world_from_look_at(np.array(p.camera_position_m), np.array(p.look_at_m))
        self.mirror = Mirror(self.intrinsics, self.camera2world, p.near_clip_m, p.far_clip_m)
        self.noise = DepthNoise()
        self.arm_rad: list[float] | None = None
        self.hand = OPEN_HAND
        self.objects: list[ObjectPose] | None = None
        self.ctx.metrics.update(waiting_for_scene=1.0, frames=0, objects=0, objects_refused=0)

    def stop(self, now: int) -> None:
        self.mirror.close()

    def on_arm_state(self, msg: msgs.wam_state_t, now: int) -> None:
        self.arm_rad = msg.position

    def on_hand_state(self, msg: msgs.hand_state_t, now: int) -> None:
        self.hand = HandAngles(msg.spread, msg.inner, msg.outer)

    def on_sim_truth(self, msg: msgs.sim_truth_t, now: int) -> None:
        self.objects = [ObjectPose(o.name, o.type, o.position, o.orientation) for o in msg.objects]

    def render(self, now: int, dt: float) -> None:
        waiting = self.arm_rad is None or self.objects is None
        self.ctx.metrics["waiting_for_scene"] = float(waiting)
        if waiting:
            return
        clock = self.ctx.perf_counter
        started = clock()
        for refusal in self.mirror.pose_objects(self.objects):
            self.ctx.log.warning("camera: cannot show %s (type %r): %s", refusal.name, refusal.type,
                                 refusal.reason)
        self.mirror.pose_robot(self.arm_rad, self.hand)
        picture = self.mirror.render()
        rendered = clock()
        depth_m = picture.depth_m
        if self.params.depth_noise:
            depth_m = noisy_depth(depth_m, self.noise, self.ctx.rng)
        noised = clock()
        frame = frame_message(now, self.intrinsics, self.camera2world, depth_m, picture.rgb, self.params)
        encoded = clock()
        self.ctx.publish("CAMERA_RGBD", frame)
        self.ctx.metrics.update(
            render_ms=1e3 * (rendered - started), noise_ms=1e3 * (noised - rendered),
            encode_ms=1e3 * (encoded - noised), total_ms=1e3 * (clock() - started),
            frame_kb=(frame.depth_size + frame.color_size) / 1e3, frames=self.ctx.metrics["frames"] + 1,
            objects=len(self.mirror.bodies), objects_refused=len(self.mirror.refused))


def frame_message(now: int, intrinsics: Intrinsics, camera2world: np.ndarray, depth_m: np.ndarray,
                  rgb: np.ndarray, params: CameraParams = CameraParams()) -> msgs.camera_rgbd_t:
    """CAMERA_RGBD for one picture, encoded as ``params`` say; depth 0 stays 0 (no reading)."""
    frame = msgs.camera_rgbd_t()
    frame.utime = now
    frame.width, frame.height = intrinsics.width, intrinsics.height
    frame.fx, frame.fy, frame.cx, frame.cy = intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy
    frame.position = camera2world[:3, 3].tolist()
    frame.orientation = list(_orientation(tuple(camera2world[:3, :3].flat)))
    frame.depth_scale = DEPTH_SCALE_M
    frame.depth_encoding = DEPTH_ENCODINGS[params.depth_encoding]
    units = np.clip(np.round(depth_m / DEPTH_SCALE_M), 0, MAX_DEPTH_UNITS).astype("<u2")
    frame.depth = encode_depth(units, frame.depth_encoding)
    frame.depth_size = len(frame.depth)
    frame.color_encoding = COLOR_ENCODINGS[params.color_encoding]
    frame.color = encode_color(rgb, frame.color_encoding, params.jpeg_quality)
    frame.color_size = len(frame.color)
    return frame


@functools.lru_cache(maxsize=1)  # a camera keeps its pose, and scipy takes 0.1 ms or more a frame
def _orientation(rotation: tuple[float, ...]) -> tuple[float, ...]:
    """The unit quaternion (x, y, z, w) of a row-major 3x3 rotation matrix."""
    return tuple(Rotation.from_matrix(np.reshape(rotation, (3, 3))).as_quat().tolist())
