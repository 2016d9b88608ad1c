#!/usr/bin/env python3
"""Measures what one camera frame costs on this machine, stage by stage, and prints it.

The camera's own pieces on the ARAT 5 cm cube scene with the arm in its neutral pose: posing the
copy of the scene and rendering it (tiny renderer), the depth noise, and building and encoding the
CAMERA_RGBD message; median and max over the frames, at both image sizes.

Usage: python scripts/bench_camera.py [--frames 30]
"""

import argparse
import time

import numpy as np

from ait.model_library import load_scene
from ait.pinhole import Intrinsics
from ait.robot.description import load_description
from services.camera.mirror import OPEN_HAND, Mirror, ObjectPose
from services.camera.noise import DepthNoise, noisy_depth
from services.camera.optics import camera2world_from_look_at
from services.camera.service import IMAGE_SIZES_PX, CameraParams, frame_message

STAGES = ("render", "noise", "encode", "total")


def frame_times_ms(width: int, height: int, frames: int) -> np.ndarray:
    """(frames, stages) ms of each stage of each frame."""
    p = CameraParams()
    intrinsics = Intrinsics.from_fov(width, height, p.vertical_fov_rad)
    camera2world = camera2world_from_look_at(np.array(p.camera_position_m), np.array(p.look_at_m))
    objects = [ObjectPose(o.name, o.type_name, o.position_m, o.orientation)
               for o in load_scene("arat_cube_50mm").instances]
    arm_rad = load_description().arm.neutral_rad
    mirror = Mirror(intrinsics, camera2world, p.near_clip_m, p.far_clip_m)
    rng, noise = np.random.default_rng(0), DepthNoise()
    times = []
    try:
        for index in range(frames):
            started = time.perf_counter()
            mirror.pose_objects(objects)
            mirror.pose_robot(arm_rad, OPEN_HAND)
            picture = mirror.render()
            rendered = time.perf_counter()
            depth_m = noisy_depth(picture.depth_m, noise, rng)
            noised = time.perf_counter()
            frame_message(index, intrinsics, camera2world, depth_m, picture.rgb).encode()
            encoded = time.perf_counter()
            times.append([rendered - started, noised - rendered, encoded - noised, encoded - started])
    finally:
        mirror.close()
    return 1e3 * np.array(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30, help="frames per image size")
    args = parser.parse_args()
    print(f"camera frame, ms (median / max over {args.frames} frames)")
    print(f"  {'size':<7}" + "".join(f"{stage:>15}" for stage in STAGES))
    for width, height in IMAGE_SIZES_PX:
        ms = frame_times_ms(width, height, args.frames)
        cells = "".join(f"{median:8.1f} /{peak:5.1f}" for median, peak in zip(np.median(ms, axis=0), ms.max(axis=0)))
        print(f"  {width}x{height}{cells}  ({1e3 / np.median(ms[:, -1]):.0f} frames/s)")


if __name__ == "__main__":
    main()
