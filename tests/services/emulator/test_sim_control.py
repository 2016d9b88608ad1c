"""SIM_CONTROL: scenes are built on request, and a request that cannot be met is refused with a
reason on SIM_EVENT, the scene left as it was."""

import math

import pytest

from ait import msgs
from services.emulator.service import EmulatorParams
from tests.services.emulator.test_grasp import sim_control

OP = msgs.sim_control_t


def request(rig, *args, **kwargs) -> msgs.sim_event_t:
    rig.sim.publish("SIM_CONTROL", sim_control(*args, **kwargs))
    return rig.last("SIM_EVENT")


def names(rig) -> set[str]:
    rig.sim.run_for(0.021)
    return {o.name for o in rig.last("SIM_TRUTH").objects}


@pytest.fixture
def rig(rig_with):
    return rig_with(EmulatorParams(scene="arat_cube_50mm", start_pose="neutral"))


def test_the_start_scene_is_in_the_truth_with_the_table(rig):
    assert names(rig) == {"table", "platform", "cube_50mm"}
    cube = rig.truth("cube_50mm")
    assert cube.touching_table and not cube.touching_hand
    assert cube.position[2] == pytest.approx(0.025, abs=0.002)


def test_spawn_place_remove_and_reset(rig):
    assert request(rig, OP.OP_SPAWN, "ball", "ball_75mm", (0.6, 0.2, 0.0375), request_id=7).accepted
    assert rig.last("SIM_EVENT").request_id == 7
    assert "ball" in names(rig)
    assert request(rig, OP.OP_PLACE, "ball", position=(0.4, -0.2, 0.0375)).accepted
    names(rig)
    assert rig.truth("ball").position[0] == pytest.approx(0.4, abs=0.005)
    assert request(rig, OP.OP_REMOVE, "ball").accepted
    assert "ball" not in names(rig)
    assert request(rig, OP.OP_RESET).accepted
    assert names(rig) == {"table", "platform", "cube_50mm"}
    reset = sim_control(OP.OP_RESET)
    reset.scene = "multi_object"
    rig.sim.publish("SIM_CONTROL", reset)
    assert rig.last("SIM_EVENT").accepted
    assert {"block_yellow", "block_wood"} <= names(rig)


@pytest.mark.parametrize("args, reason", [
    ((OP.OP_SPAWN, "x", "teapot", (0.5, 0.3, 0.05)), "unknown object type 'teapot'"),
    ((OP.OP_SPAWN, "cube_50mm", "cube_50mm", (0.5, 0.3, 0.05)), "an object named 'cube_50mm' is already"),
    ((OP.OP_SPAWN, "y", "cube_50mm", (0.5, 0.1, 0.025)), "inside cube_50mm"),
    ((OP.OP_SPAWN, "z", "cube_50mm", (0.5, 0.3, -0.02)), "inside table"),
    ((OP.OP_SPAWN, "w", "cube_50mm", (9.0, 0.0, 0.1)), "far outside the workspace"),
    ((OP.OP_PLACE, "ghost", "", (0.5, 0.3, 0.05)), "no object named 'ghost'"),
    ((OP.OP_PLACE, "cube_50mm", "", (0.5, -0.5, 0.05)), "inside platform"),
    ((OP.OP_REMOVE, "ghost"), "no object named 'ghost'"),
])
def test_impossible_requests_are_refused_with_a_reason_and_change_nothing(rig, args, reason):
    rig.sim.run_for(0.021)
    before = {o.name: tuple(round(c, 4) for c in o.position) for o in rig.last("SIM_TRUTH").objects}
    event = request(rig, *args)
    assert not event.accepted
    assert reason in event.reason
    rig.sim.run_for(0.021)
    after = {o.name: tuple(round(c, 4) for c in o.position) for o in rig.last("SIM_TRUTH").objects}
    assert after == before


def test_an_unknown_scene_is_refused(rig):
    reset = sim_control(OP.OP_RESET)
    reset.scene = "moon_base"
    rig.sim.publish("SIM_CONTROL", reset)
    event = rig.last("SIM_EVENT")
    assert not event.accepted and "cannot load scene 'moon_base'" in event.reason
    assert names(rig) == {"table", "platform", "cube_50mm"}


def test_malformed_requests_are_dropped_and_counted(rig):
    bad = sim_control(OP.OP_SPAWN, "n", "cube_50mm", (0.5, math.nan, 0.05))
    rig.sim.publish("SIM_CONTROL", bad)
    rig.sim.publish("SIM_CONTROL", sim_control(OP.OP_PLACE, "cube_50mm", orientation=(0, 0, 0, 0)))
    host = rig.sim.hosts[0]
    assert host.rejects[("SIM_CONTROL", "non-finite position")] == 1
    assert host.rejects[("SIM_CONTROL", "orientation not a unit quaternion")] == 1
    assert names(rig) == {"table", "platform", "cube_50mm"}
