"""The perception service in lockstep, on the real bus, beside the real emulator and camera: OBJECTS
at 10 Hz with ids that stay over a static scene, an object moved keeps its id, the arm passing in
front of it does not drop it, and bad frames leave the last good objects published, stale, with the
reasons counted. SIM_TRUTH is read here only to judge what perception says."""

import logging

import numpy as np
import pytest

from ait import msgs
from ait.images import decode_depth
from ait.robot.description import load_description
from ait.runtime import Lockstep
from services.camera import Camera
from services.emulator import Emulator
from services.emulator.service import EmulatorParams
from services.perception.service import Perception, PerceptionParams
from services.perception.tracking import TrackerParams
from tests.fixtures.ik import grasp_ik, palm_down_at
from tests.fixtures.services import JointHold
from tests.services.camera.conftest import sim_truth, wam_state

DESCRIPTION = load_description()
NEUTRAL_RAD = DESCRIPTION.arm.neutral_rad
CUBE = "cube_75mm"
CUBE_HALF_M = 0.0375
FRAME_US = 100_000
PALM_ABOVE_GRASP_M = 0.1


class Rig:
    """Emulator (the ARAT 7.5 cm cube scene), a joint controller holding the arm, camera and
    perception in lockstep; OBJECTS, SIM_TRUTH and perception's heartbeats kept as they come."""

    def __init__(self, params: PerceptionParams = PerceptionParams()):
        self.sim = Lockstep(seed=1)
        self.sim.add(Emulator, EmulatorParams(scene="arat_cube_75mm", start_pose="neutral"))
        self.hold: JointHold = self.sim.add(JointHold)
        self.hold.target = NEUTRAL_RAD
        self.sim.add(Camera)
        self.perception: Perception = self.sim.add(Perception, params)
        self.objects: list[msgs.objects_t] = []
        self.truth: dict[int, msgs.sim_truth_t] = {}
        self.sim.tap("OBJECTS", lambda channel, data, now: self.objects.append(msgs.objects_t.decode(data)))
        self.sim.tap("SIM_TRUTH", lambda channel, data, now: self.truth.update({now: msgs.sim_truth_t.decode(data)}))

    def cube_at(self, utime: int) -> np.ndarray:
        return np.array(next(o.position for o in self.truth[utime].objects if o.name == CUBE))

    def since(self, utime: int) -> list[msgs.objects_t]:
        return [m for m in self.objects if m.utime >= utime]


def cube_tracks(message: msgs.objects_t) -> list[msgs.detected_object_t]:
    return [o for o in message.objects if o.type == CUBE]


@pytest.fixture(scope="module")
def rig():
    """One rig for the module's tests, which run in order on it: static, moved, occluded."""
    rig = Rig(PerceptionParams(tracker=TrackerParams(drop_after_s=0.3)))
    yield rig
    rig.sim.close()


def test_objects_come_at_10_hz_with_one_id_for_the_cube_over_a_static_scene(rig):
    rig.sim.run_for(3.0)
    assert len(rig.objects) >= 30, "one OBJECTS per camera frame, 10 Hz: at least the contract's 5 Hz"
    frame_times = [m.frame_utime for m in rig.objects if not m.stale]
    assert set(np.diff(frame_times)) == {FRAME_US}
    confirmed = rig.objects[3:]  # after confirm_hits frames
    assert all(not m.stale for m in confirmed)
    ids = {o.track_id for m in confirmed for o in cube_tracks(m)}
    assert len(ids) == 1 and all(len(cube_tracks(m)) == 1 for m in confirmed)
    [track] = cube_tracks(rig.objects[-1])
    assert np.linalg.norm(np.subtract(track.position[:2], rig.cube_at(rig.objects[-1].frame_utime)[:2])) < 0.02
    assert track.last_seen_utime == rig.objects[-1].frame_utime
    assert rig.perception.ctx.metrics["frames_skipped"] == 0


def test_a_cube_placed_elsewhere_keeps_its_id(rig):
    [before] = cube_tracks(rig.objects[-1])
    place = msgs.sim_control_t()
    place.op, place.name, place.request_id = msgs.sim_control_t.OP_PLACE, CUBE, 7
    place.position, place.orientation = [0.6, -0.05, CUBE_HALF_M], [0.0, 0.0, 0.0, 1.0]
    moved_at = rig.sim.now
    rig.sim.publish("SIM_CONTROL", place)
    rig.sim.run_for(1.0)
    after = rig.since(moved_at)
    assert {o.track_id for m in after for o in cube_tracks(m)} == {before.track_id}
    [track] = cube_tracks(after[-1])
    assert np.linalg.norm(np.subtract(track.position[:2], [0.6, -0.05])) < 0.02


def move_arm(rig: Rig, start: np.ndarray, end: np.ndarray, seconds: float) -> None:
    for fraction in np.linspace(0, 1, round(seconds * 50)):
        rig.hold.target = start + fraction * (end - start)
        rig.sim.run_for(0.02)


def test_the_arm_passing_in_front_of_the_cube_does_not_drop_its_track(rig):
    [before] = cube_tracks(rig.objects[-1])
    centre = np.array(before.position)
    camera_m = np.array(rig.sim.hosts[2].service.camera2world[:3, 3])
    palm_in_front = centre + 0.35 * (camera_m - centre) - [0.0, 0.0, PALM_ABOVE_GRASP_M]
    in_front = grasp_ik(DESCRIPTION, palm_down_at(palm_in_front), NEUTRAL_RAD)
    started = rig.sim.now
    move_arm(rig, NEUTRAL_RAD, in_front, 1.5)
    rig.sim.run_for(1.0)
    move_arm(rig, in_front, NEUTRAL_RAD, 1.5)
    rig.sim.run_for(0.5)
    during = rig.since(started)
    assert all([o.track_id for o in cube_tracks(m)] == [before.track_id] for m in during)
    unseen = [m for m in during if cube_tracks(m)[0].last_seen_utime < m.frame_utime]
    assert len(unseen) * FRAME_US / 1e6 > rig.perception.params.tracker.drop_after_s, \
        "hidden for longer than a missed track is kept"
    assert cube_tracks(during[-1])[0].last_seen_utime == during[-1].frame_utime, "seen again"


@pytest.fixture(scope="module")
def recorded_frames() -> list[msgs.camera_rgbd_t]:
    """Five frames of the camera's (noisy) view of the 7.5 cm cube scene, the arm at neutral."""
    sim = Lockstep(seed=2)
    sim.add(Camera)
    frames = []
    sim.tap("CAMERA_RGBD", lambda channel, data, now: frames.append(msgs.camera_rgbd_t.decode(data)))
    sim.publish("ARM_STATE", wam_state())
    sim.publish("SIM_TRUTH", sim_truth("arat_cube_75mm"))
    sim.run_for(0.5)
    sim.close()
    return frames


class Replay:
    """Perception alone, fed frames by the test at the times it asks for."""

    def __init__(self, frames: list[msgs.camera_rgbd_t]):
        self.frames = frames
        self.sim = Lockstep(seed=1)
        self.perception: Perception = self.sim.add(Perception)
        self.objects: list[msgs.objects_t] = []
        self.heartbeats: list[msgs.heartbeat_t] = []
        self.sim.tap("OBJECTS", lambda channel, data, now: self.objects.append(msgs.objects_t.decode(data)))
        self.sim.tap("HEARTBEAT", lambda channel, data, now: self.heartbeats.append(msgs.heartbeat_t.decode(data)))
        self.sim.publish("ARM_STATE", wam_state())
        self.sim.start()
        self.start_us = self.sim.now

    def send(self, at_s: float, change=lambda frame: None) -> msgs.camera_rgbd_t:
        """A recorded frame, taken at ``at_s`` after the start and changed by ``change``, on the bus."""
        self.sim.run_until(self.start_us + round(at_s * 1e6))
        frame = msgs.camera_rgbd_t.decode(self.frames[round(at_s * 10) % len(self.frames)].encode())
        frame.utime = self.sim.now
        change(frame)
        self.sim.publish("CAMERA_RGBD", frame)
        return frame

    @property
    def state(self) -> tuple[int, str]:
        host = self.sim.hosts[0]
        return host.state, host.detail


def with_depth(frame: msgs.camera_rgbd_t, units: np.ndarray) -> None:
    frame.depth_encoding, frame.depth = msgs.camera_rgbd_t.DEPTH_RAW, units.astype("<u2").tobytes()
    frame.depth_size = len(frame.depth)


def no_readings(frame: msgs.camera_rgbd_t) -> None:
    with_depth(frame, np.zeros(frame.width * frame.height))


def a_wall_1m_away(frame: msgs.camera_rgbd_t) -> None:
    with_depth(frame, np.full(frame.width * frame.height, 1000))


def no_focal_length(frame: msgs.camera_rgbd_t) -> None:
    frame.fx = float("nan")


def too_narrow(frame: msgs.camera_rgbd_t) -> None:
    """Raw depth, whose size validation checks against the image's (a deflated one is the service's
    to refuse)."""
    with_depth(frame, decode_depth(frame.depth, frame.depth_encoding, frame.width, frame.height))
    frame.width -= 1


def test_bad_frames_are_skipped_by_reason_and_the_last_good_objects_go_on_stale(recorded_frames, caplog):
    replay = Replay(recorded_frames)
    for i in range(5):
        replay.send(0.1 * i)
    [good] = [m for m in replay.objects if m.utime == replay.sim.now]
    assert not good.stale and [o.type for o in good.objects] == [CUBE]
    with caplog.at_level(logging.INFO, logger="ait.perception"):
        for at_s, change in [(0.5, no_readings), (0.6, no_readings), (0.7, a_wall_1m_away)]:
            replay.send(at_s, change)
            [stale] = [m for m in replay.objects if m.utime == replay.sim.now]
            assert stale.stale and stale.frame_utime == good.frame_utime
            assert stale.objects[0].encode() == good.objects[0].encode(), "the last good objects, as they were"
            if change is no_readings:
                assert replay.state == (msgs.heartbeat_t.STATE_DEGRADED,
                                        "skipping frames: depth has no reading (every pixel is 0)")
        replay.send(0.8, no_focal_length)  # refused by validation: never reaches the service
        replay.send(0.9, too_narrow)
        replay.sim.run_until(replay.start_us + 1_500_000)
        stale_times = [m.utime - replay.start_us for m in replay.objects if m.utime > replay.start_us + 700_000]
        assert stale_times == [1_000_000, 1_200_000, 1_400_000], "5 Hz without frames"
        assert replay.state == (msgs.heartbeat_t.STATE_DEGRADED, "skipping frames: no camera frame for 0.2 s")
        replay.send(1.5)
    [again] = [m for m in replay.objects if m.utime == replay.sim.now]
    assert not again.stale and [o.track_id for o in again.objects] == [o.track_id for o in good.objects]
    assert replay.state[0] == msgs.heartbeat_t.STATE_RUNNING

    [heartbeat] = [h for h in replay.heartbeats if h.utime == replay.start_us + 1_000_000]
    assert (heartbeat.state, heartbeat.detail) == (msgs.heartbeat_t.STATE_DEGRADED,
                                                   "skipping frames: no camera frame for 0.2 s")
    metrics = dict(zip(heartbeat.metric_names, heartbeat.metric_values))
    assert metrics["frames_skipped"] == 3
    assert metrics["skipped: depth has no reading (every pixel is #)"] == 2
    assert metrics["skipped: no table in view: the largest plane is tilted # deg from horizontal"] == 1
    assert sum(r.count for r in heartbeat.rejects if r.channel == "CAMERA_RGBD") == 2
    skipping = [r.getMessage() for r in caplog.records if "skipping frames" in r.getMessage()]
    assert len(skipping) == 3, "once per change of reason: no readings, the wall, no frames"


def moved_1_cm(frame: msgs.camera_rgbd_t) -> None:
    frame.position = [frame.position[0] + 0.01, *frame.position[1:]]


def zoomed(frame: msgs.camera_rgbd_t) -> None:
    frame.fx, frame.fy = 1.01 * frame.fx, 1.01 * frame.fy


def test_the_table_is_found_once_and_again_only_for_another_camera_pose_or_intrinsics(recorded_frames):
    replay = Replay(recorded_frames)
    metrics = replay.perception.ctx.metrics
    for i in range(4):
        replay.send(0.1 * i)
    assert (metrics["frames"], metrics["tables_found"]) == (4, 1), "kept over a static view"
    known = replay.perception.table
    replay.send(0.4, moved_1_cm)
    assert metrics["tables_found"] == 2 and replay.perception.table is not known
    replay.send(0.5, moved_1_cm)
    assert metrics["tables_found"] == 2, "kept for the camera where it is now"
    replay.send(0.6, zoomed)
    replay.send(0.7)
    assert (metrics["frames"], metrics["tables_found"]) == (8, 4)
    assert metrics["detections"] == 1
