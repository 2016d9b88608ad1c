import numpy as np
import pybullet
import pytest

from ait.model_library import load_object, load_scene, object_types, rest_height, scene_names
from ait.model_library.pybullet_builder import object_pose, place, spawn

STEPS_PER_S = 240  # PyBullet's default time step


def settle(client: int, seconds: float) -> None:
    for _ in range(round(seconds * STEPS_PER_S)):
        pybullet.stepSimulation(physicsClientId=client)


def spawn_on_table(client: int, type_name: str, x: float, y: float, drop_m: float = 0.0) -> int:
    """Builds the bare table of the ``empty`` scene and the object above it, ``drop_m`` off its top."""
    table = load_scene("empty").placement("table")
    spawn(client, load_object("table"), table.position_m, table.orientation)
    model = load_object(type_name)
    return spawn(client, model, (x, y, rest_height(model) + drop_m))


@pytest.mark.parametrize("type_name", object_types())
def test_every_object_spawns_where_asked_with_its_mass_and_hinges(client, type_name):
    model = load_object(type_name)
    pose = ((0.5, 0.1, 0.3), (0.0, 0.0, 0.3826834, 0.9238795))
    body = spawn(client, model, *pose)
    np.testing.assert_allclose(np.concatenate(object_pose(client, body)), np.concatenate(pose), atol=1e-6)
    mass, lateral_friction = pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[:2]
    expected_mass = 0.0 if model.fixed else model.mass_kg
    assert (mass, lateral_friction) == pytest.approx((expected_mass, model.friction.lateral))
    assert pybullet.getNumJoints(body, physicsClientId=client) == len(model.links)


def test_a_cube_dropped_from_1_cm_comes_to_rest_on_the_table(client):
    cube = spawn_on_table(client, "cube_50mm", 0.5, 0.1, drop_m=0.01)
    settle(client, 1.0)
    position, orientation = object_pose(client, cube)
    assert position[2] == pytest.approx(0.025, abs=1e-3)
    assert abs(orientation[3]) == pytest.approx(1.0, abs=1e-4)
    assert np.linalg.norm(pybullet.getBaseVelocity(cube, physicsClientId=client)[0]) < 1e-3


@pytest.mark.parametrize("type_name, rolls", [("ball_75mm", True), ("cube_75mm", False)])
def test_a_small_push_rolls_the_ball_away_but_not_the_cube(client, type_name, rolls):
    body = spawn_on_table(client, type_name, 0.5, 0.0)
    settle(client, 0.2)
    start = np.array(object_pose(client, body)[0])
    pybullet.resetBaseVelocity(body, (0.3, 0.0, 0.0), physicsClientId=client)
    settle(client, 2.0)
    travelled = np.linalg.norm(np.array(object_pose(client, body)[0]) - start)
    assert travelled > 0.05 if rolls else travelled < 0.02


def test_the_door_opens_up_to_its_limit_while_the_lever_stays_where_it_is(client):
    door_model = load_object("door")
    door = spawn(client, door_model, (0.75, -0.15, rest_height(door_model)))
    panel, lever = range(2)
    for _ in range(2 * STEPS_PER_S):
        pybullet.applyExternalForce(door, panel, (-20.0, 0.0, 0.0), (0.7, 0.0, 0.3), pybullet.WORLD_FRAME,
                                    physicsClientId=client)
        pybullet.stepSimulation(physicsClientId=client)
    opened = pybullet.getJointState(door, panel, physicsClientId=client)[0]
    assert opened == pytest.approx(door_model.links[panel].hinge.upper_rad, abs=0.02)
    assert pybullet.getJointState(door, lever, physicsClientId=client)[0] == pytest.approx(0.0, abs=1e-3)


def test_placing_an_object_puts_its_frame_not_its_centre_of_mass_at_the_pose(client):
    bowl = spawn(client, load_object("bowl"), (0.0, 0.0, 1.0))
    pose = ((0.6, -0.35, 0.2), (0.0, 0.0, 0.0, 1.0))
    place(client, bowl, *pose)
    np.testing.assert_allclose(object_pose(client, bowl)[0], pose[0], atol=1e-9)
    centre_of_mass = pybullet.getBasePositionAndOrientation(bowl, physicsClientId=client)[0]
    assert centre_of_mass[2] == pytest.approx(0.2 + load_object("bowl").center_of_mass_m[2])


@pytest.mark.parametrize("name", scene_names())
def test_a_scenes_objects_settle_where_placed_touching_only_the_table(client, name):
    scene = load_scene(name)
    bodies = {spawn(client, load_object(p.type_name), p.position_m, p.orientation): p
              for p in scene.instances}
    table = next(body for body, placement in bodies.items() if placement.type_name == "table")
    settle(client, 0.5)
    pairs = {(contact[1], contact[2]) for contact in pybullet.getContactPoints(physicsClientId=client)}
    touching = {pair for pair in pairs if pair[0] != pair[1] and table not in pair}
    assert not touching, [(bodies[a].name, bodies[b].name) for a, b in touching]
    for body, placement in bodies.items():
        np.testing.assert_allclose(object_pose(client, body)[0], placement.position_m, atol=1e-3,
                                   err_msg=placement.name)
