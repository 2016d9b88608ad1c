#!/usr/bin/env python3
"""Measures what the camera costs on this machine, in CPU time, and prints it.

1. One frame, stage by stage, in CPU ms (median and max over the frames, at both image sizes): posing
   the copy of the scene and rendering it (tiny renderer), the depth noise, building and encoding the
   CAMERA_RGBD message, and publishing it as the runtime does (validated, encoded to bytes). The ARAT
   5 cm cube scene with the arm in its neutral pose.
2. Its inputs as the runtime hands them over (decoded, validated, handled), in CPU us per message, and
   per frame at the rig's rates (the contract's, 10 frames a second); with the frame, the core share
   at 10 Hz.
3. Real time: `ait run camera` as its own process for --seconds, on a private LCM URL, fed its inputs
   at the rig's rates: the process's CPU (`cpu_share` of its heartbeats, 1.0 = one core), which also
   counts what 2. leaves out: LCM's receive thread and the loop waking for every message.

Usage: python scripts/bench_camera.py [--frames 30] [--seconds 20]
"""

import argparse
import os
import random
import subprocess
import sys
import time
from pathlib import Path

import lcm
import numpy as np

from ait import msgs
from ait.contract import channel as contract_channel
from ait.model_library import load_scene
from ait.robot.description import load_description
from ait.runtime.host import ServiceHost
from services.camera import Camera
from services.camera.mirror import OPEN_HAND, ObjectPose
from services.camera.noise import noisy_depth
from services.camera.service import IMAGE_SIZES_PX, CameraParams, frame_message

AIT = str(Path(sys.executable).with_name("ait"))
SCENE = "arat_cube_50mm"
FRAME_HZ = 10.0
STAGES = ("render", "noise", "encode", "publish", "total")
MESSAGES_PER_INPUT = 2000


def payloads() -> dict[str, bytes]:
    """A payload for each of the camera's input channels, as the emulator would send it: the arm
    neutral, the hand open, the scene's objects where it puts them."""
    arm = msgs.wam_state_t()
    arm.position = list(load_description().arm.neutral_rad)
    truth = msgs.sim_truth_t()
    for placement in load_scene(SCENE).instances:
        obj = msgs.sim_object_t()
        obj.name, obj.type = placement.name, placement.type_name
        obj.position, obj.orientation = list(placement.position_m), list(placement.orientation)
        truth.objects.append(obj)
    truth.num_objects = len(truth.objects)
    by_type = {msgs.wam_state_t: arm, msgs.hand_state_t: msgs.hand_state_t(), msgs.sim_truth_t: truth}
    return {i.channel: by_type[contract_channel(i.channel).type].encode() for i in Camera.inputs}


def camera_host(params: CameraParams) -> ServiceHost:
    """The camera started under a host, as in real time, publishing into nothing."""
    host = ServiceHost(Camera, params, publish_bytes=lambda channel, data: None, rng=np.random.default_rng(0),
                       pid=os.getpid(), measure_wall_time=True)
    host.start(0)
    return host


def frame_times_ms(width: int, height: int, frames: int) -> np.ndarray:
    """(frames, stages) CPU ms of each stage of each frame."""
    params = CameraParams(width_px=width, height_px=height)
    host = camera_host(params)
    camera = host.service
    objects = [ObjectPose(o.name, o.type_name, o.position_m, o.orientation) for o in load_scene(SCENE).instances]
    arm_rad = load_description().arm.neutral_rad
    clock = time.thread_time
    times = []
    try:
        for index in range(frames):
            started = clock()
            camera.mirror.pose_objects(objects)
            camera.mirror.pose_robot(arm_rad, OPEN_HAND)
            picture = camera.mirror.render()
            rendered = clock()
            depth_m = noisy_depth(picture.depth_m, camera.noise, host.ctx.rng)
            noised = clock()
            frame = frame_message(index, camera.intrinsics, camera.camera2world, depth_m, picture.rgb, params)
            encoded = clock()
            host.publish("CAMERA_RGBD", frame)
            published = clock()
            times.append([rendered - started, noised - rendered, encoded - noised, published - encoded,
                          published - started])
    finally:
        host.stop(0)
    return 1e3 * np.array(times)


def input_us() -> dict[str, float]:
    """CPU us the runtime spends on one message of each input channel, its handler's work included."""
    host = camera_host(CameraParams())
    out = {}
    try:
        for channel, data in payloads().items():
            started = time.thread_time()
            for _ in range(MESSAGES_PER_INPUT):
                host.deliver(channel, data, 0)
            out[channel] = 1e6 * (time.thread_time() - started) / MESSAGES_PER_INPUT
    finally:
        host.stop(0)
    if host.rejects or host.handler_errors:
        raise RuntimeError("the camera refused the bench's inputs")
    return out


def realtime(seconds: float) -> dict:
    """The camera in its own process, fed at the rig's rates: its heartbeats' figures."""
    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    process = subprocess.Popen([AIT, "run", "camera", "--url", url], env={**os.environ, "LCM_DEFAULT_URL": url},
                               stderr=subprocess.DEVNULL)
    lc = lcm.LCM(url)
    beats = []
    lc.subscribe("HEARTBEAT", lambda channel, data: beats.append(msgs.heartbeat_t.decode(data)))
    periods = {i.channel: 1.0 / contract_channel(i.channel).rate_hz for i in Camera.inputs}
    feed = payloads()
    try:
        start = time.monotonic()
        due = dict.fromkeys(periods, start)
        while time.monotonic() < start + seconds:
            now = time.monotonic()
            for channel, data in feed.items():
                if due[channel] <= now:
                    lc.publish(channel, data)
                    due[channel] += periods[channel]
            while lc.handle_timeout(0) > 0:
                pass
            time.sleep(max(0.0, min(due.values()) - time.monotonic()))
    finally:
        process.terminate()
        process.wait()
    # the windows of a camera that has rendered a frame, but for its first (start-up) and last
    metrics = [dict(zip(b.metric_names, b.metric_values)) for b in beats if b.name == "camera"]
    windows = [m for m in metrics if m.get("frames", 0) > 0][1:-1]
    if not windows:
        raise RuntimeError("the camera published no heartbeat with a frame")
    return {"cpu_share": float(np.median([m["cpu_share"] for m in windows])),
            "cpu_share_max": max(m["cpu_share"] for m in windows),
            "total_ms": float(np.median([m["total_ms"] for m in windows])), "windows": len(windows)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30, help="frames per image size")
    parser.add_argument("--seconds", type=float, default=20.0, help="length of the real-time run; 0: none")
    args = parser.parse_args()
    print(f"camera frame, CPU ms (median / max over {args.frames} frames)")
    print(f"  {'size':<7}" + "".join(f"{stage:>14}" for stage in STAGES))
    frame_ms = {}
    for width, height in IMAGE_SIZES_PX:
        ms = frame_times_ms(width, height, args.frames)
        frame_ms[width, height] = np.median(ms[:, -1])
        cells = "".join(f"{median:7.2f} /{peak:5.1f}" for median, peak in zip(np.median(ms, axis=0), ms.max(axis=0)))
        print(f"  {width}x{height}{cells}")
    print(f"inputs, CPU per message (decoded, validated, handled) and per frame at the rig's rates, {FRAME_HZ:g} Hz")
    inputs_ms = 0.0
    for channel, us in input_us().items():
        rate_hz = contract_channel(channel).rate_hz
        inputs_ms += us * 1e-3 * rate_hz / FRAME_HZ
        print(f"  {channel:<11}{rate_hz:6.0f} Hz {us:7.1f} us  {us * 1e-3 * rate_hz / FRAME_HZ:6.2f} ms a frame")
    for (width, height), ms in frame_ms.items():
        total_ms = ms + inputs_ms
        print(f"  {width}x{height}: {ms:.2f} + {inputs_ms:.2f} = {total_ms:.2f} ms a frame, "
              f"{total_ms * FRAME_HZ / 1e3:.3f} core at {FRAME_HZ:g} Hz")
    if args.seconds > 0:
        rt = realtime(args.seconds)
        print(f"real time, 320x240, {args.seconds:g} s, fed at the rig's rates")
        print(f"  camera process CPU {rt['cpu_share']:.3f} core (median of {rt['windows']} 1-s windows; most "
              f"{rt['cpu_share_max']:.3f}); a frame {rt['total_ms']:.1f} ms of wall time")


if __name__ == "__main__":
    main()
