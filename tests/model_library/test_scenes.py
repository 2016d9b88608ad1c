import numpy as np
import pytest

from ait.model_library import load_object, load_scene, rest_height, scene_names
from tests.fixtures.model_library import assert_refused

ARAT_OBJECTS = ["cube_25mm", "cube_50mm", "cube_75mm", "cube_100mm", "ball_75mm"]
WORKSPACE_X_M, WORKSPACE_Y_M = (0.2, 0.8), (-0.8, 0.2)  # the paper's top-down plots


def test_the_library_has_a_scene_per_experiment():
    assert set(scene_names()) == {"empty", *(f"arat_{name}" for name in ARAT_OBJECTS), "box_and_blocks",
                                  "multi_object", "kitchen", "door"}


@pytest.mark.parametrize("name", scene_names())
def test_every_scene_stands_on_the_table_within_the_workspace(name):
    scene = load_scene(name)
    table = scene.placement("table")
    assert table.type_name == "table" and table.position_m[2] + rest_height(load_object("table")) == 0.0
    for placement in scene.instances[1:]:
        x, y, _ = placement.position_m
        assert WORKSPACE_X_M[0] <= x <= WORKSPACE_X_M[1] and WORKSPACE_Y_M[0] <= y <= WORKSPACE_Y_M[1]


@pytest.mark.parametrize("object_type", ARAT_OBJECTS)
def test_arat_objects_start_on_the_left_and_go_to_the_platform_on_the_right(object_type):
    scene = load_scene(f"arat_{object_type}")
    assert scene.robot_start == "neutral"
    assert [p.name for p in scene.instances] == ["table", "platform", object_type]
    target, platform = scene.placement(object_type), scene.placement("platform")
    assert target.type_name == object_type and 0.0 <= target.position_m[1] <= 0.15
    assert platform.position_m[1] < -0.3
    assert target.position_m[2] == pytest.approx(rest_height(load_object(object_type)))


def test_the_multi_object_blocks_are_a_yellow_and_a_wooden_one_20_cm_apart():
    scene = load_scene("multi_object")
    yellow, wooden = scene.placement("block_yellow"), scene.placement("block_wood")
    assert (yellow.type_name, wooden.type_name) == ("cube_75mm_yellow", "cube_75mm")
    assert np.linalg.norm(np.subtract(yellow.position_m, wooden.position_m)) == pytest.approx(0.2)


def test_an_instance_named_as_in_the_base_scene_replaces_it(library):
    library.write("scenes", "moved_table", """\
        extends: empty
        instances:
          - {name: table, type: table, position_m: [0.7, -0.25, -0.02]}
        """)
    scene = load_scene("moved_table")
    assert scene.robot_start == "home"
    assert [(p.name, p.position_m) for p in scene.instances] == [("table", (0.7, -0.25, -0.02))]


# Each kind of bad scene file: (file, change, field named, reason matched).
BAD_SCENES = {
    "instance name twice": ("multi_object", lambda d: d["instances"][1].update(name="block_yellow"),
                            "instances[1].name", "'block_yellow' names two instances"),
    "unknown object type": ("kitchen", lambda d: d["instances"][0].update(type="teapot"), "instances[0].type",
                            "expected one of .*got 'teapot'"),
    "unknown robot pose": ("door", lambda d: d.update(robot_start="ready"), "robot_start",
                           "expected one of home, neutral"),
    "unknown field": ("kitchen", lambda d: d["instances"][2].update(colour="red"), "instances[2].colour",
                      "unknown field"),
    "position and on_table_m": ("kitchen", lambda d: d["instances"][0].update(position_m=[0.4, 0, 0]),
                                "instances[0].position_m", "either position_m or on_table_m"),
    "a 3-D spot on the table": ("kitchen", lambda d: d["instances"][0].update(on_table_m=[0.4, 0, 0.1]),
                                "instances[0].on_table_m", "list of 2 numbers"),
    "orientation not unit": ("door", lambda d: d["instances"][0].update(orientation=[0, 0, 0, 2]),
                             "instances[0].orientation", "unit quaternion"),
    "no instances": ("empty", lambda d: d.update(instances=[]), "instances", "at least 1"),
}


@pytest.mark.parametrize("name, change, field, reason", BAD_SCENES.values(), ids=BAD_SCENES)
def test_a_bad_scene_file_is_refused_with_file_field_and_reason(library, name, change, field, reason):
    path = library.edit("scenes", name, change)
    assert_refused(lambda: load_scene(name), path, field, reason)


def test_a_scene_is_refused_when_one_of_its_objects_is(library):
    broken = library.edit("objects", "bowl", lambda d: d.pop("mass_kg"))
    assert_refused(lambda: load_scene("kitchen"), broken, "mass_kg", "missing")
