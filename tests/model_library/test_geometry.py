import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ait.model_library import bounding_box, load_object, rest_height


def quaternion(axis: str, angle_rad: float) -> tuple[float, ...]:
    return tuple(Rotation.from_euler(axis, angle_rad).as_quat())


def test_a_cube_turned_about_z_takes_more_room_but_stands_as_high():
    cube = load_object("cube_100mm")
    low, high = bounding_box(cube)
    np.testing.assert_allclose((low, high), [[-0.05] * 3, [0.05] * 3])
    low, high = bounding_box(cube, quaternion("z", math.pi / 4))
    np.testing.assert_allclose(high, [0.05 * math.sqrt(2), 0.05 * math.sqrt(2), 0.05])
    assert rest_height(cube, quaternion("z", 0.3)) == pytest.approx(0.05)


def test_a_can_on_its_side_rests_on_its_radius():
    can = load_object("soda_can")
    assert rest_height(can) == pytest.approx(0.061)
    assert rest_height(can, quaternion("x", math.pi / 2)) == pytest.approx(0.033)
    low, high = bounding_box(can, quaternion("x", math.pi / 4))
    assert high[2] == pytest.approx(0.061 / math.sqrt(2) + 0.033 / math.sqrt(2))


def test_the_bowl_stands_on_its_wall_and_base_and_is_as_wide_as_its_rim():
    bowl = load_object("bowl")
    low, high = bounding_box(bowl)
    assert high[0] == pytest.approx(0.087, abs=1e-3) and low[1] == pytest.approx(-high[1], abs=1e-3)
    assert rest_height(bowl) == pytest.approx(0.0361, abs=1e-4)


def test_the_doors_box_includes_its_panel_and_lever():
    door = load_object("door")
    low, high = bounding_box(door)
    assert low[0] < -0.04  # the lever stands out of the panel toward the robot
    assert rest_height(door) == pytest.approx(0.32)
