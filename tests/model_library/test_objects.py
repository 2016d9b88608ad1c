import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ait.model_library import bounding_box, load_object, object_types
from ait.validation import INNER_LINK_MAX_RAD, SPREAD_MAX_RAD
from tests.fixtures.model_library import assert_refused

WOOD_DENSITY_KG_M3 = 650.0
CUBES = {"cube_25mm": 0.025, "cube_50mm": 0.05, "cube_75mm": 0.075, "cube_100mm": 0.1}
GRASPABLE = ["ball_75mm", *CUBES, "cube_75mm_yellow", "soda_can", "glass", "canteen", "door"]


def test_the_library_has_every_object_of_the_experiments():
    assert set(object_types()) == {
        "table", "release_platform", "partition", *CUBES, "cube_75mm_yellow", "ball_75mm",
        "soda_can", "glass", "canteen", "bowl", "door"}


@pytest.mark.parametrize("type_name", object_types())
def test_every_object_loads_and_its_frame_is_the_centre_of_its_bounding_box(type_name):
    model = load_object(type_name)
    assert model.type_name == type_name
    low, high = bounding_box(model)
    np.testing.assert_allclose((low + high) / 2, 0, atol=1e-3)


def test_loads_are_cached():
    assert load_object("cube_50mm") is load_object("cube_50mm")


@pytest.mark.parametrize("type_name, edge_m", CUBES.items())
def test_cube_masses_are_wood_density_times_volume(type_name, edge_m):
    assert load_object(type_name).mass_kg == pytest.approx(WOOD_DENSITY_KG_M3 * edge_m**3, rel=0.01)


def test_fixtures_are_fixed_and_everything_else_is_free():
    fixtures = {"table", "release_platform", "partition", "door"}
    assert {name for name in object_types() if load_object(name).fixed} == fixtures


@pytest.mark.parametrize("type_name", GRASPABLE)
def test_grasps_approach_along_a_unit_palm_normal_with_a_preshape_the_hand_can_take(type_name):
    model = load_object(type_name)
    assert model.grasps
    for grasp in model.grasps:
        palm_normal = Rotation.from_quat(grasp.orientation).apply([0, 0, 1])
        assert np.linalg.norm(grasp.approach) == pytest.approx(1.0)
        np.testing.assert_allclose(grasp.approach, palm_normal, atol=1e-3)
        inner_links = (grasp.preshape.f1_rad, grasp.preshape.f2_rad, grasp.preshape.f3_rad)
        assert all(0 <= angle <= INNER_LINK_MAX_RAD for angle in inner_links)
        assert 0 <= grasp.preshape.spread_rad <= SPREAD_MAX_RAD
        assert 0 <= grasp.squeeze <= 1
        assert 0 < grasp.cone.half_angle_rad < math.pi / 2


GRASP_FRAME_PAST_PALM_M = 0.045


@pytest.mark.parametrize("type_name", GRASPABLE)
def test_grasps_close_on_the_object_and_launch_from_outside_it(type_name):
    model = load_object(type_name)
    low, high = bounding_box(model)
    for grasp in model.grasps:  # the grasp frame is 4.5 cm past the palm: near the object, maybe above it
        assert np.all(low - GRASP_FRAME_PAST_PALM_M <= grasp.position_m), grasp.name
        assert np.all(grasp.position_m <= high + GRASP_FRAME_PAST_PALM_M), grasp.name
        assert not (np.all(low <= grasp.launch_point_m) and np.all(grasp.launch_point_m <= high)), grasp.name


def test_a_cubes_grasps_come_from_every_side_since_its_faces_look_alike():
    cube = load_object("cube_50mm")
    approaches = {grasp.name: tuple(np.round(grasp.approach, 6) + 0.0) for grasp in cube.grasps}
    assert approaches == {"top_0": (0, 0, -1), "top_90": (0, 0, -1), "top_180": (0, 0, -1), "top_270": (0, 0, -1)}
    quarter_turn = Rotation.from_euler("z", cube.symmetry.yaw_period_rad)
    turned = quarter_turn * Rotation.from_quat(cube.grasp("top_0").orientation)
    assert turned.approx_equal(Rotation.from_quat(cube.grasp("top_90").orientation), atol=1e-6)


def test_sizes_share_the_cube_grasps_and_add_their_own_preshape():
    small, large = load_object("cube_25mm"), load_object("cube_100mm")
    assert [g.orientation for g in small.grasps] == [g.orientation for g in large.grasps]
    assert small.grasp("top_0").preshape.f1_rad > large.grasp("top_0").preshape.f1_rad  # closes further


def test_the_yellow_block_is_the_wooden_one_painted():
    wooden, yellow = load_object("cube_75mm"), load_object("cube_75mm_yellow")
    assert yellow.rgba != wooden.rgba
    assert yellow.geometry == wooden.geometry and yellow.mass_kg == wooden.mass_kg
    assert yellow.grasps == wooden.grasps


def test_pourables_pour_and_the_bowl_is_poured_into():
    for type_name in ("soda_can", "glass", "canteen"):
        model = load_object(type_name)
        assert model.affordances.pour is not None and {"grasp", "pour"} <= {p.task for p in model.compliance}
    bowl = load_object("bowl")
    assert bowl.affordances.fill.radius_m == pytest.approx(0.08)
    glass, can = load_object("glass"), load_object("soda_can")
    assert glass.profile("grasp").deadband_n < can.profile("grasp").deadband_n  # the glass yields sooner


def test_the_door_has_a_hinged_panel_a_lever_on_it_and_a_grasp_on_the_lever():
    door = load_object("door")
    assert [(link.name, link.parent) for link in door.links] == [("panel", "base"), ("lever", "panel")]
    assert door.grasp("lever").link == "lever"
    assert door.profile("door_lever").reference_force_n == (0.0, 0.0, -10.0)
    with pytest.raises(KeyError, match="known: door_lever, door_swing"):
        door.profile("pour")


# Each kind of bad object file: (file to break, change, field named, reason matched).
BAD_OBJECTS = {
    "missing field": ("ball_75mm", lambda d: d.pop("mass_kg"), "mass_kg", "missing"),
    "misspelt field": ("ball_75mm", lambda d: d.update(mass_g=d.pop("mass_kg")), "mass_kg",
                       "is 'mass_g' a misspelling"),
    "unknown field": ("ball_75mm", lambda d: d.update(colour="red"), "colour", "unknown field"),
    "text for a number": ("ball_75mm", lambda d: d.update(mass_kg="heavy"), "mass_kg", "expected a number"),
    "YAML 1.1 exponent": ("ball_75mm", lambda d: d["friction"].update(rolling="1e-4"), "friction.rolling",
                          "write it with a dot"),
    "negative mass": ("ball_75mm", lambda d: d.update(mass_kg=-0.1), "mass_kg", "must be > 0"),
    "flat box": ("table", lambda d: d["geometry"][0].update(size_m=[0.8, 0.0, 0.04]), "geometry[0].size_m",
                 "must be > 0"),
    "unknown shape": ("table", lambda d: d["geometry"][0].update(shape="cone"), "geometry[0].shape",
                      "expected one of box, sphere, cylinder"),
    "no geometry": ("table", lambda d: d.update(geometry=[]), "geometry", "at least 1"),
    "colour above 1": ("table", lambda d: d.update(rgba=[1, 1, 2, 1]), "rgba", r"in \[0, 1\]"),
    "quaternion not unit": ("ball_75mm", lambda d: d["grasps"][0].update(orientation=[1, 1, 0, 0]),
                            "grasps[0].orientation", "unit quaternion"),
    "approach not unit": ("ball_75mm", lambda d: d["grasps"][0].update(approach=[0, 0, -2]),
                          "grasps[0].approach", "unit vector"),
    "approach off the palm": ("ball_75mm", lambda d: d["grasps"][0].update(approach=[0, 0, 1]),
                              "grasps[0].approach", "grasp frame's z axis"),
    "finger beyond its range": ("ball_75mm", lambda d: d["grasps"][0]["preshape"].update(f2_rad=2.5),
                                "grasps[0].preshape.f2_rad", r"in \[0, 2.443\]"),
    "spread beyond pi": ("ball_75mm", lambda d: d["grasps"][0]["preshape"].update(spread_rad=4.0),
                         "grasps[0].preshape.spread_rad", r"in \[0, 3.14159\]"),
    "squeeze above 1": ("ball_75mm", lambda d: d["grasps"][0].update(squeeze=1.5), "grasps[0].squeeze",
                        r"in \[0, 1\]"),
    "flat capture cone": ("ball_75mm", lambda d: d["grasps"][0]["cone"].update(half_angle_rad=0.0),
                          "grasps[0].cone.half_angle_rad", r"in \(0, 1.5708\)"),
    "grasp name twice": ("ball_75mm", lambda d: d["grasps"].append(dict(d["grasps"][0])), "grasps[1].name",
                         "'top_0' is used twice"),
    "yaw period not dividing a turn": ("ball_75mm", lambda d: d["symmetry"].update(yaw_period_rad=1.0),
                                       "symmetry.yaw_period_rad", "2 pi / n"),
    "hinge limits reversed": ("door", lambda d: d["links"][0]["hinge"].update(upper_rad=-1.0),
                              "links[0].hinge.upper_rad", "must be >= 0"),
    "link on an unknown parent": ("door", lambda d: d["links"][1].update(parent="frame"), "links[1].parent",
                                  "expected one of base, panel, got 'frame'"),
    "grasp on an unknown link": ("door", lambda d: d["grasps"][0].update(link="knob"), "grasps[0].link",
                                 "expected one of base, panel, lever"),
    "pour past upside down": ("soda_can", lambda d: d["affordances"]["pour"].update(tilt_angle_rad=3.5),
                              "affordances.pour.tilt_angle_rad", r"in \(0, 3.14159\)"),
    "profile without a deadband_n": ("table", lambda d: d["compliance"]["free"].pop("deadband_n"),
                                   "compliance.free.deadband_n", "missing"),
}


@pytest.mark.parametrize("type_name, change, field, reason", BAD_OBJECTS.values(), ids=BAD_OBJECTS)
def test_a_bad_object_file_is_refused_with_file_field_and_reason(library, type_name, change, field, reason):
    path = library.edit("objects", type_name, change)
    assert_refused(lambda: load_object(type_name), path, field, reason)


def test_a_fault_in_a_shared_part_is_blamed_on_the_shared_file(library):
    shared = library.edit("objects", "_cube", lambda d: d["grasps"][0].update(approach=[0, 1, 0]))
    assert_refused(lambda: load_object("cube_50mm"), shared, "grasps[0].approach", "grasp frame's z axis")


def test_a_field_missing_after_extends_is_blamed_on_the_file_that_lacks_it(library):
    path = library.edit("objects", "cube_50mm", lambda d: d["grasps"][0].pop("preshape"))
    assert_refused(lambda: load_object("cube_50mm"), path, "grasps[0].preshape", "missing")


def test_an_unknown_type_is_refused_with_the_known_ones(library):
    assert_refused(lambda: load_object("_cube"), library.path("objects", "_cube"), "",
                   r"no such object \(known: ball_75mm, bowl, ")
