"""The fixtures a preshaped hand must clear, against boxes and points worked out by hand."""

import numpy as np

from services.assist.clearance import fingers_clear, fixtures_below

AREA = ((0.4, -0.6, 0.1), (0.6, -0.4, 0.4))  # above a 10 cm platform, 20 cm square
PALM_DOWN = np.diag([1.0, -1.0, -1.0, 1.0])  # grasp frame: z down, x along the world's x


def at(position) -> np.ndarray:
    pose = PALM_DOWN.copy()
    pose[:3, 3] = position
    return pose


def test_the_platform_is_the_column_under_the_release_area():
    (lower, upper), = fixtures_below(AREA)
    np.testing.assert_array_equal(lower, [0.4, -0.6, -np.inf])
    np.testing.assert_array_equal(upper, [0.6, -0.4, 0.1])
    assert fixtures_below(None) == ()


def test_a_finger_over_the_platform_is_caught_and_one_beside_it_clears():
    fixtures = fixtures_below(AREA)
    tip = np.array([[0.0, 0.13, 0.04]])  # grasp frame: 13 cm along y, 4 cm below the grasp frame
    # grasp frame 6 cm above the table, 20 cm from the platform's edge: the tip (grasp y 0.13 is world
    # y -0.13) reaches to 7 cm from it, 2 cm above the table
    assert fingers_clear(tip, at((0.5, -0.2, 0.06)), fixtures, 0.02)
    # 10 cm from the edge: the tip is 3 cm over the platform's footprint, below its top
    assert not fingers_clear(tip, at((0.5, -0.3, 0.06)), fixtures, 0.02)
    # 14.5 cm: 1.5 cm short of the edge, inside the 2 cm clearance
    assert not fingers_clear(tip, at((0.5, -0.255, 0.06)), fixtures, 0.02)
    assert fingers_clear(tip, at((0.5, -0.255, 0.06)), fixtures, 0.01)


def test_above_the_platform_top_the_fingers_clear_it():
    tip = np.array([[0.0, 0.13, 0.04]])
    assert fingers_clear(tip, at((0.5, -0.3, 0.165)), fixtures_below(AREA), 0.02)  # tip 2.5 cm above the top
    assert not fingers_clear(tip, at((0.5, -0.3, 0.155)), fixtures_below(AREA), 0.02)  # 1.5 cm


def test_without_fixtures_every_pose_clears():
    assert fingers_clear(np.zeros((4, 3)), at((0.5, -0.5, 0.0)), (), 0.02)
