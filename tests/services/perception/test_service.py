"""The perception service in lockstep, on the real bus, beside the real emulator and camera: OBJECTS
at 10 Hz with ids that stay over a static scene, an object moved keeps its id, the arm passing in
front of it does not drop it, and bad frames leave the last good objects published, stale, with the
reasons counted. SIM_TRUTH is read here only to judge what perception says."""

import numpy as np
import pytest

from ait import msgs
from ait.robot import load_description
from ait.runtime import Lockstep
from ait.services.camera import Camera
from ait.services.emulator import Emulator
from ait.services.emulator.service import EmulatorParams
from ait.services.perception.service import Perception, PerceptionParams
from tests.fixtures.ik import grasp_ik, palm_down_at
from tests.fixtures.services import JointHold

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
    rig = Rig(PerceptionParams(drop_after_s=0.3))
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
    assert len(unseen) * FRAME_US / 1e6 > rig.perception.params.drop_after_s, \
        "hidden for longer than a missed track is kept"
    assert cube_tracks(during[-1])[0].last_seen_utime == during[-1].frame_utime, "seen again"
