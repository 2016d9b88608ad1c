#!/usr/bin/env python3
"""Measures what one perception frame costs on this machine, stage by stage, and prints it.

Frames of the ARAT 7.5 cm cube scene rendered by the camera's mirror with the camera's noise, the
arm in its neutral pose and the hand preshaped; each frame through every stage (cloud, plane, self
filter, segmentation, template matching, ICP); median and max over the frames, at both image sizes.
Rendering is not counted: it is the camera's cost. First, the template cache is built afresh in a
temporary folder: its build time and its size on disk.

Usage: python scripts/bench_perception.py [--frames 20]
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from ait.model_library import load_scene
from ait.pinhole import Intrinsics
from ait.robot.description import load_description
from services.camera.mirror import HandAngles, Mirror, ObjectPose
from services.camera.noise import DepthNoise, noisy_depth
from services.camera.optics import camera2world_from_look_at
from services.camera.service import IMAGE_SIZES_PX, CameraParams
from services.perception.cloud import DepthFrame
from services.perception.pipeline import STAGES, perceive
from services.perception.self_filter import RobotFilter, robot_joint_angles
from services.perception.templates import Templates, cache_path, load_templates

HAND = HandAngles(0.0, (0.9, 0.9, 0.9), (0.3, 0.3, 0.3))


def frame_times_ms(width: int, height: int, frames: int, templates: Templates) -> tuple[np.ndarray, int, int]:
    """(frames, stages + total) ms of each stage of each frame, and the candidates and detections
    of the last."""
    p = CameraParams()
    intrinsics = Intrinsics.from_fov(width, height, p.vertical_fov_rad)
    camera2world = camera2world_from_look_at(np.array(p.camera_position_m), np.array(p.look_at_m))
    objects = [ObjectPose(o.name, o.type_name, o.position_m, o.orientation)
               for o in load_scene("arat_cube_75mm").instances]
    description = load_description()
    arm_rad = description.arm.neutral_rad
    joint_rad = robot_joint_angles(arm_rad, HAND.spread_rad, HAND.inner_rad, HAND.outer_rad)
    robot = RobotFilter(description)
    mirror = Mirror(intrinsics, camera2world, p.near_clip_m, p.far_clip_m)
    rng, noise = np.random.default_rng(0), DepthNoise()
    mirror.pose_objects(objects)
    mirror.pose_robot(arm_rad, HAND)
    exact_m = mirror.render().depth_m
    mirror.close()
    times = []
    for _ in range(frames):
        frame = DepthFrame(noisy_depth(exact_m, noise, rng), intrinsics, camera2world)
        result = perceive(frame, joint_rad, robot, time.perf_counter, templates=templates)
        stages = [result.stage_s[stage] for stage in STAGES]
        times.append([*stages, sum(stages)])
    return 1e3 * np.array(times), len(result.candidates), len(result.detections)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20, help="frames per image size")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as cache:
        started = time.perf_counter()
        templates = load_templates(cache_dir=cache)
        built_s = time.perf_counter() - started
        size = Path(cache_path(cache_dir=cache)).stat().st_size
    print(f"templates: {len(templates.yaw_rad)} of {len(templates.types)} types, cache built in "
          f"{1e3 * built_s:.0f} ms, {size / 1e3:.0f} kB on disk")
    print(f"perception frame, ms (median / max over {args.frames} frames)")
    print(f"  {'size':<7}" + "".join(f"{stage:>15}" for stage in (*STAGES, "total")))
    for width, height in IMAGE_SIZES_PX:
        ms, found, recognised = frame_times_ms(width, height, args.frames, templates)
        cells = "".join(f"{median:8.1f} /{peak:5.1f}" for median, peak in zip(np.median(ms, axis=0), ms.max(axis=0)))
        print(f"  {width}x{height}{cells}  ({found} candidates, {recognised} recognised)")


if __name__ == "__main__":
    main()
