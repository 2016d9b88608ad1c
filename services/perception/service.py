"""Perception: CAMERA_RGBD, with the robot's joint angles, to OBJECTS, the tracked objects on the table.

Each frame goes through the pipeline (table, robot self-filter, segmentation, recognition) with the
arm as ARM_STATE had it when the frame was taken, and its detections through the tracker, which
misses a track only where the frame shows its object whole: out of the picture, partly behind
something nearer (the depth image says) or close to the robot (its filter takes the robot's points,
and its hand covers what it holds or reaches), a track is kept as it was. OBJECTS go out once per
usable frame. The table found in a frame is handed to the next frame of the same camera (the same
intrinsics and pose), which keeps it while it still shows it (metric ``tables_found``: how often
RANSAC had to find it).

A frame that cannot be used is skipped and counted by reason (metrics ``skipped: <reason>``, the
numbers in it as #), the heartbeat says DEGRADED with the reason (logged once per change), and the
last good objects go out again marked stale. A frame the runtime's validation refuses never
arrives (the heartbeat's rejects count it): when no OBJECTS went out for a watch period, the last
good objects go out stale all the same, so OBJECTS keep their 5 Hz whatever the camera does.
"""

import re
from collections import deque
from dataclasses import dataclass

import numpy as np

from ait import msgs
from ait.robot.description import load_description
from ait.runtime import Input, Periodic, Service, Trouble, param
from services.perception.cloud import BadFrame, DepthFrame, decode_frame
from services.perception.occlusion import seen_in
from services.perception.pipeline import PipelineParams, perceive
from services.perception.plane import Table
from services.perception.self_filter import RobotFilter, robot_joint_angles
from services.perception.templates import load_templates
from services.perception.tracking import Track, Tracker, TrackerParams

WATCH_HZ = 5.0  # OBJECTS' least rate by the contract
ARM_HISTORY = 25  # ARM_STATEs kept (0.5 s at 50 Hz) to find the arm as it was at a frame's time
OPEN_FLAT_HAND = (0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))  # spread, inner, outer (rad) until HAND_STATE
NUMBER = re.compile(r"[-+]?(\d+(\.\d*)?(e[-+]?\d+)?|nan|inf)", re.IGNORECASE)


@dataclass(frozen=True)
class PerceptionParams:
    self_filter_margin_m: float = param(0.025, "the robot's shapes grown by this much take its points out "
                                               "(covers joint errors of about 1 deg)")
    hidden_near_robot_m: float = param(0.1, "a track this close to the robot's shapes is hidden by it "
                                            "(held or reached), not missed")
    in_front_m: float = param(0.1, "a depth reading this much nearer than a track's position is something in "
                                   "front of it; more than an object's own half size")
    object_radius_m: float = param(0.04, "about a track's position, the part of the picture that must show its "
                                         "object whole for a missing detection to be a miss")
    pipeline: PipelineParams = param(PipelineParams(), "each frame's stages: table, segmentation, recognition, ICP")
    tracker: TrackerParams = param(TrackerParams(), "tracks across frames: gating, confirmation, smoothing")


class Perception(Service):
    """Tracks the objects on the table from CAMERA_RGBD and the robot's joint angles."""

    name = "perception"
    background = True  # its frames may wait for the user's commands and the arm's control
    Params = PerceptionParams
    inputs = (
        Input("CAMERA_RGBD", "on_frame"),
        Input("ARM_STATE", "on_arm_state"),
        Input("HAND_STATE", "on_hand_state"),
    )
    outputs = ("OBJECTS",)
    periodic = (Periodic("watch", hz=WATCH_HZ),)

    def start(self, now: int) -> None:
        p = self.params
        description = load_description()
        self.robot = RobotFilter(description, p.self_filter_margin_m)
        self.near_robot = RobotFilter(description, p.hidden_near_robot_m)
        self.templates = load_templates()  # from the disk cache, built there on first use
        self.tracker = Tracker(p.tracker)
        self.arm: deque[tuple[int, list[float]]] = deque(maxlen=ARM_HISTORY)
        self.hand = OPEN_FLAT_HAND
        self.table: tuple[tuple, Table] | None = None  # the camera that last showed the table, and the table
        self.good: tuple[int, list[Track]] = (0, [])  # the last usable frame's time (0: none) and tracks
        self.published_us: int | None = None
        self.skipping = Trouble(self.ctx, "perception", "skipping frames", "frames usable again")
        self.ctx.metrics.update(frames=0, frames_skipped=0, detections=0, tracks=0, tables_found=0)

    def on_arm_state(self, msg: msgs.wam_state_t, now: int) -> None:
        self.arm.append((msg.utime, msg.position))

    def on_hand_state(self, msg: msgs.hand_state_t, now: int) -> None:
        self.hand = (msg.spread, msg.inner, msg.outer)

    def on_frame(self, msg: msgs.camera_rgbd_t, now: int) -> None:
        clock = self.ctx.perf_counter
        started = clock()
        try:
            if not self.arm:
                raise BadFrame("no ARM_STATE yet: the robot cannot be told from the objects")
            frame = decode_frame(msg.width, msg.height, msg.fx, msg.fy, msg.cx, msg.cy, msg.position,
                                 msg.orientation, msg.depth_scale, msg.depth, msg.depth_encoding)
            decoded = clock()
            joints = robot_joint_angles(self._arm_at(msg.utime), *self.hand)
            camera = (frame.intrinsics, frame.camera2world.tobytes())
            known = self.table[1] if self.table is not None and self.table[0] == camera else None
            result = perceive(frame, joints, self.robot, clock, self.params.pipeline, self.templates, known)
        except BadFrame as bad:
            return self._skip(bad.reason, now)
        perceived = clock()
        self.table = (camera, result.table)
        tracks = self.tracker.update(msg.utime, result.detections, self._visibility(frame, joints))
        self.good = (msg.utime, tracks)
        self.skipping.report("")
        self._publish(now, stale=False)
        m = self.ctx.metrics
        m.update({f"{stage}_ms": 1e3 * s for stage, s in result.stage_s.items()})
        m.update(decode_ms=1e3 * (decoded - started), track_ms=1e3 * (clock() - perceived),
                 frame_ms=1e3 * (clock() - started), frames=m["frames"] + 1, detections=len(result.detections),
                 tracks=len(tracks), tables_found=m["tables_found"] + (not result.table_kept))

    def watch(self, now: int, dt: float) -> None:
        """The last good objects again, stale, when no frame brought any for a watch period."""
        if self.published_us is not None and now - self.published_us < round(1e6 / WATCH_HZ):
            return
        if self.published_us is not None:
            self._skipping(f"no camera frame for {1 / WATCH_HZ:.1f} s")
        self._publish(now, stale=True)

    def _visibility(self, frame: DepthFrame, joints: dict[str, float]):
        p = self.params
        return lambda positions_m: (seen_in(frame, positions_m, p.in_front_m, p.object_radius_m)
                                    & ~self.near_robot.robot_points(positions_m, joints))

    def _arm_at(self, utime: int) -> list[float]:
        """The arm's joint angles at or just before ``utime`` (the oldest kept if all are later)."""
        return next((q for t, q in reversed(self.arm) if t <= utime), self.arm[0][1])

    def _skip(self, reason: str, now: int) -> None:
        key = f"skipped: {NUMBER.sub('#', reason)}"
        m = self.ctx.metrics
        m["frames_skipped"] += 1
        m[key] = m.get(key, 0) + 1
        self._skipping(reason)
        self._publish(now, stale=True)

    def _skipping(self, reason: str) -> None:
        """Skipping frames, for this reason: numbers aside, the same reason is the same problem."""
        self.skipping.report(reason, NUMBER.sub("#", reason))

    def _publish(self, now: int, stale: bool) -> None:
        frame_utime, tracks = self.good
        self.ctx.publish("OBJECTS", objects_message(now, frame_utime, tracks, stale))
        self.published_us = now


def objects_message(now: int, frame_utime: int, tracks: list[Track], stale: bool) -> msgs.objects_t:
    """OBJECTS for the tracks of the frame taken at ``frame_utime``."""
    msg = msgs.objects_t()
    msg.utime, msg.frame_utime, msg.stale = now, frame_utime, stale
    for track in tracks:
        obj = msgs.detected_object_t()
        obj.track_id, obj.type = track.track_id, track.type
        obj.position = track.position_m.tolist()
        obj.orientation = track.orientation_xyzw.tolist()
        obj.score = float(np.clip(track.score, 0.0, 1.0))
        obj.last_seen_utime = track.last_seen_utime
        msg.objects.append(obj)
    msg.num_objects = len(msg.objects)
    return msg
