"""The simulation-only OBJECTS stand-in beside the emulator (lockstep, real PyBullet)."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.runtime import Lockstep, ParamError
from services.emulator import Emulator
from services.emulator.service import EmulatorParams
from services.sim_objects import SimObjects
from services.sim_objects.service import SimObjectsParams, seen_yaw


def run(params: SimObjectsParams, seconds: float = 2.0, seed: int = 1):
    objects, truths = [], []
    with Lockstep(seed=seed) as sim:
        sim.add(Emulator, EmulatorParams(scene="multi_object"))
        sim.add(SimObjects, params)
        sim.tap("OBJECTS", lambda channel, data, now: objects.append((now, msgs.objects_t.decode(data))))
        sim.tap("SIM_TRUTH", lambda channel, data, now: truths.append(msgs.sim_truth_t.decode(data)))
        sim.start()
        sim.run_for(seconds)
    return objects, truths


def test_the_blocks_are_reported_at_the_rate_with_noise_latency_and_stable_ids():
    objects, truths = run(SimObjectsParams(rate_hz=10.0, latency_s=0.1, position_noise_m=0.005,
                                           detection_probability=1.0))
    assert len(objects) == pytest.approx(20, abs=2)
    truth = {o.name: o for o in truths[-1].objects}
    for now, msg in objects[-10:]:
        assert now - msg.frame_utime == pytest.approx(100_000, abs=40_000), "the scene of 0.1 s ago"
        assert sorted((o.track_id, o.type) for o in msg.objects) == [(0, "cube_75mm_yellow"), (1, "cube_75mm")], \
            "the platform-less scene's two blocks; the table is a fixture"
    errors = [np.subtract(o.position, truth["block_yellow" if o.track_id == 0 else "block_wood"].position)
              for _, msg in objects for o in msg.objects]
    assert np.std(errors) == pytest.approx(0.005, rel=0.3)


def test_missed_objects_are_kept_with_their_last_seen_time_then_dropped():
    objects, _ = run(SimObjectsParams(detection_probability=0.0))
    assert all(msg.num_objects == 0 for _, msg in objects), "never detected, never reported"
    objects, _ = run(SimObjectsParams(detection_probability=0.5, keep_s=0.05), seconds=3.0)
    counts = [msg.num_objects for _, msg in objects]
    assert 0 in counts and 2 in counts
    assert all(now - o.last_seen_utime <= 100_000 + 50_000 + 1 for now, msg in objects for o in msg.objects)


def test_the_same_seed_gives_the_same_reports():
    first, second = run(SimObjectsParams(), 1.0), run(SimObjectsParams(), 1.0)
    assert [m.encode() for _, m in first[0]] == [m.encode() for _, m in second[0]]


def test_a_probability_outside_0_to_1_is_refused():
    with pytest.raises(ParamError, match="detection_probability: must be in"):
        SimObjectsParams(detection_probability=1.5)


def quaternion(euler: str, *angles_rad: float) -> np.ndarray:
    return Rotation.from_euler(euler, angles_rad).as_quat()


def test_objects_are_seen_upright_turned_within_their_symmetry_as_perception_fits_them():
    quarter = math.pi / 2
    assert seen_yaw(quaternion("z", 0.3), quarter, 0.0) == pytest.approx(0.3)
    assert seen_yaw(quaternion("z", 2.0), quarter, 0.0) == pytest.approx(2.0 - quarter), "a cube: within a quarter"
    assert seen_yaw(quaternion("z", 0.3), quarter, 0.05) == pytest.approx(0.35)
    # tumbled onto a side face (x up), then turned 0.3 about the world's z: its y axis, at a yaw of
    # a quarter turn and 0.3, is the level one after x
    assert seen_yaw(quaternion("yz", -quarter, 0.3), quarter, 0.0) == pytest.approx(0.3)
    assert seen_yaw(quaternion("xyz", 0.7, 1.1, 0.4), 0.0, 0.05) == 0.0, "a rolled ball: any yaw looks alike"


def test_an_object_that_fell_out_of_the_lab_is_out_of_sight_and_the_others_still_reported():
    """PyBullet's world has no floor: a block knocked off the table falls on, and one OBJECTS with it
    past the contract's 10 m would be refused whole (the assist would see no object at all)."""
    from ait.runtime.host import ServiceHost

    sent = []
    host = ServiceHost(SimObjects, SimObjectsParams(latency_s=0.0, detection_probability=1.0),
                       publish_bytes=lambda channel, data: sent.append(msgs.objects_t.decode(data)),
                       rng=np.random.default_rng(0), pid=0, measure_wall_time=False)
    host.start(0)
    truth = msgs.sim_truth_t()
    truth.utime = 100_000
    for name, z in (("on_table", 0.05), ("falling", -9.9), ("fallen", -10.1)):
        obj = msgs.sim_object_t()
        obj.name, obj.type, obj.position, obj.orientation = name, "cube_75mm", (0.5, 0.1, z), (0, 0, 0, 1)
        truth.objects.append(obj)
    truth.num_objects = len(truth.objects)
    host.deliver("SIM_TRUTH", truth.encode(), 100_000)
    publish = next(timer for timer in host.timers if timer.name == "publish")
    publish.fire(200_000, 0.1, 0.0)
    assert host.handler_errors == 0
    assert [(o.track_id, round(o.position[2], 1)) for o in sent[-1].objects] == [(0, 0.1), (1, -9.9)]
