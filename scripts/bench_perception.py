#!/usr/bin/env python3
"""Measures what one perception frame costs on this machine, stage by stage, and prints it.

Frames of the ARAT 7.5 cm cube scene rendered by the camera's mirror with the camera's noise, the
arm in its neutral pose and the hand preshaped, each encoded as the camera sends it (CAMERA_RGBD,
depth deflated, colour JPEG). Each frame's bytes go to the perception service through its host as
the bus delivers them, one after the other as at 10 Hz, so that what the service keeps from frame
to frame is kept here too; the stages are the service's own timings (its heartbeat metrics):

- decode: the bytes to the frame (the host's decoding and validation of the message, then the
  service's checks and the depth inflated and scaled);
- cloud, plane, self filter, segmentation, template matching (recognise), ICP (refine);
- track: the tracker's update and OBJECTS built, validated, encoded and published;
- total: the whole delivery, from the bytes to OBJECTS.

Median and max over the frames, at both image sizes; the max includes each size's first frame,
which finds what later frames keep. Rendering and encoding are not counted: they are the camera's
cost. First, the template cache is built afresh in a temporary folder: its build time and its size
on disk.

Usage: python scripts/bench_perception.py [--frames 20]
"""

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads, as ait does in every rig process

import numpy as np  # noqa: E402

from ait import msgs
from ait.model_library import load_scene
from ait.pinhole import Intrinsics
from ait.robot.description import load_description
from ait.runtime.host import ServiceHost
from services.camera.mirror import HandAngles, Mirror, ObjectPose
from services.camera.noise import DepthNoise, noisy_depth
from services.camera.optics import camera2world_from_look_at
from services.camera.service import IMAGE_SIZES_PX, CameraParams, frame_message
from services.perception.pipeline import STAGES
from services.perception.service import Perception
from services.perception.templates import CACHE_ENV_VAR, cache_path, load_templates

HAND = HandAngles(0.0, (0.9, 0.9, 0.9), (0.3, 0.3, 0.3))
FRAME_US = 100_000
COLUMNS = ("decode", *STAGES, "track", "total")


def encoded_frames(width: int, height: int, frames: int) -> tuple[list[bytes], list[float]]:
    """CAMERA_RGBD payloads of the scene, fresh noise in each, and the arm's joint angles."""
    p = CameraParams()
    intrinsics = Intrinsics.from_fov(width, height, p.vertical_fov_rad)
    camera2world = camera2world_from_look_at(np.array(p.camera_position_m), np.array(p.look_at_m))
    objects = [ObjectPose(o.name, o.type_name, o.position_m, o.orientation)
               for o in load_scene("arat_cube_75mm").instances]
    arm_rad = list(load_description().arm.neutral_rad)
    mirror = Mirror(intrinsics, camera2world, p.near_clip_m, p.far_clip_m)
    rng, noise = np.random.default_rng(0), DepthNoise()
    mirror.pose_objects(objects)
    mirror.pose_robot(arm_rad, HAND)
    picture = mirror.render()
    mirror.close()
    return [frame_message((i + 1) * FRAME_US, intrinsics, camera2world, noisy_depth(picture.depth_m, noise, rng),
                          picture.rgb, p).encode() for i in range(frames)], arm_rad


def frame_times_ms(width: int, height: int, frames: int) -> tuple[np.ndarray, int, int]:
    """(frames, COLUMNS) ms of each frame, and the last frame's detections and the tracks it left."""
    payloads, arm_rad = encoded_frames(width, height, frames)
    host = ServiceHost(Perception, Perception.Params(), publish_bytes=lambda channel, data: None,
                       rng=np.random.default_rng(0), pid=os.getpid(), measure_wall_time=True)
    host.start(0)
    hand = msgs.hand_state_t()
    hand.spread, hand.inner, hand.outer = HAND.spread_rad, list(HAND.inner_rad), list(HAND.outer_rad)
    hand.breakaway, hand.pad_force = [False] * 3, [0.0] * 4
    host.deliver("HAND_STATE", hand.encode(), 0)
    wam = msgs.wam_state_t()
    wam.position, wam.velocity, wam.torque = arm_rad, [0.0] * 7, [0.0] * 7
    wam.safety, wam.safety_reason = msgs.wam_state_t.SAFETY_ACTIVE, ""
    host.deliver("ARM_STATE", wam.encode(), 0)
    metrics, times = host.service.ctx.metrics, []
    for i, payload in enumerate(payloads):
        now = (i + 1) * FRAME_US
        frames_before = metrics["frames"]
        started = time.perf_counter()
        host.deliver("CAMERA_RGBD", payload, now)
        total_ms = 1e3 * (time.perf_counter() - started)
        if metrics["frames"] != frames_before + 1:
            skipped = {key: n for key, n in metrics.items() if key.startswith("skipped")}
            raise RuntimeError(f"perception did not use a bench frame: {host.handler_errors} handler errors, "
                               f"{host.rejects.report()} rejected, {skipped}")
        host_ms = total_ms - metrics["frame_ms"]  # the message decoded and validated before the handler
        times.append([host_ms + metrics["decode_ms"], *(metrics[f"{stage}_ms"] for stage in STAGES),
                      metrics["track_ms"], total_ms])
    host.stop(len(payloads) * FRAME_US)
    return np.array(times), int(metrics["detections"]), int(metrics["tracks"])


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
        os.environ[CACHE_ENV_VAR] = cache  # the service reads the same cache
        print(f"perception frame, ms (median / max over {args.frames} frames), from CAMERA_RGBD's bytes to OBJECTS")
        print(f"  {'size':<7}" + "".join(f"{column:>15}" for column in COLUMNS))
        for width, height in IMAGE_SIZES_PX:
            ms, recognised, tracks = frame_times_ms(width, height, args.frames)
            medians, peaks = np.median(ms, axis=0), ms.max(axis=0)
            cells = "".join(f"{median:8.1f} /{peak:5.1f}" for median, peak in zip(medians, peaks))
            print(f"  {width}x{height}{cells}  ({recognised} recognised, {tracks} tracks)")


if __name__ == "__main__":
    main()
