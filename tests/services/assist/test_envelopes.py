"""Capture envelopes against values worked out by hand from the paper's formulas."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ait.model_library.objects import load_object
from services.assist.envelopes import (
    CostGains,
    Envelope,
    grasp_cost,
    in_envelope,
    progress,
    ranked,
    rotation_cost,
    translation_cost,
    world_envelopes,
)

IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])
YAW_90 = np.array([0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)])
# from above: the grasp at the origin, the launch point 15 cm up, 3 cm wide there widening by 0.5 rad
TOP = Envelope("top", np.zeros(3), np.array([0.0, 0.0, 0.15]), IDENTITY, 0.5, 0.03)


@pytest.mark.parametrize("hand, t", [((0.0, 0.0, 0.15), 1.0), ((0.0, 0.0, 0.0), 0.0), ((0.05, 0.0, 0.075), 0.5),
                                     ((0.0, 0.0, -0.03), -0.2), ((0.0, 0.0, 0.3), 2.0)])
def test_progress_is_1_at_the_launch_point_and_0_at_the_grasp(hand, t):
    assert progress(TOP, np.array(hand)) == pytest.approx(t)


def test_the_cone_widens_from_the_grasp_to_the_launch_point():
    # halfway: 0.03 + 0.5 x 0.15 x tan(0.5) = 0.07097 m off the axis
    assert in_envelope(TOP, np.array([0.0709, 0.0, 0.075]))
    assert not in_envelope(TOP, np.array([0.0711, 0.0, 0.075]))
    assert in_envelope(TOP, np.array([0.0, 0.0299, 0.0])) and not in_envelope(TOP, np.array([0.0, 0.0301, 0.0]))


def test_a_hand_beyond_the_launch_point_or_far_past_the_grasp_is_not_captured():
    assert translation_cost(TOP, np.array([0.0, 0.0, 0.16])) == math.inf
    assert translation_cost(TOP, np.array([0.0, 0.0, -0.031])) == math.inf, "past the grasp by more than the radius"
    assert translation_cost(TOP, np.array([0.025, 0.0, -0.02])) == math.inf, "0.032 m from it, aside"
    assert translation_cost(TOP, np.array([0.0, 0.0, 0.03])) == pytest.approx(0.2)


def test_a_hand_just_past_the_grasp_stays_captured_at_no_cost():
    assert in_envelope(TOP, np.array([0.0, 0.0, -0.029])) and in_envelope(TOP, np.array([0.015, 0.0, -0.02]))
    assert translation_cost(TOP, np.array([0.01, 0.0, -0.01])) == 0.0


def test_rotation_cost_is_the_quaternion_dot_product():
    assert rotation_cost(IDENTITY, IDENTITY) == 1.0
    assert rotation_cost(IDENTITY, -IDENTITY) == 1.0, "q and -q are one orientation"
    assert rotation_cost(IDENTITY, YAW_90) == pytest.approx(math.cos(math.pi / 4))
    assert rotation_cost(IDENTITY, np.array([1.0, 0.0, 0.0, 0.0])) == 0.0, "half a turn"


def test_grasp_cost_by_hand():
    hand = np.array([0.0, 0.0, 0.075])  # t = 0.5
    gains = CostGains(k_t=2.0, k_r=1.0)
    assert grasp_cost(TOP, hand, IDENTITY, True, gains) == pytest.approx(1.0)  # 2 x 0.5 / (1 x 1)
    assert grasp_cost(TOP, hand, YAW_90, True, gains) == pytest.approx(1.0 / math.cos(math.pi / 4))
    assert grasp_cost(TOP, hand, IDENTITY, False, gains) == math.inf, "c_kin: out of the arm's reach"
    assert grasp_cost(TOP, hand, np.array([1.0, 0.0, 0.0, 0.0]), True, gains) == math.inf


def test_grasps_are_ranked_by_cost_and_filtered_by_the_threshold():
    turned = Envelope("turned", np.zeros(3), np.array([0.0, 0.0, 0.15]), YAW_90, 0.5, 0.03)
    hand = np.array([0.0, 0.0, 0.075])
    assert [e.name for _, e in ranked([turned, TOP], hand, IDENTITY, [True, True], threshold=2.0)] == ["top", "turned"]
    assert [e.name for _, e in ranked([turned, TOP], hand, IDENTITY, [True, True], threshold=0.6)] == ["top"]
    assert ranked([turned, TOP], hand, IDENTITY, [True, False], threshold=0.6) == []


def test_envelopes_follow_the_object_pose():
    cube = load_object("cube_50mm")
    envelopes = {e.name: e for e in world_envelopes(cube.grasps, (0.6, 0.1, 0.025), YAW_90)}
    np.testing.assert_allclose(envelopes["top_0"].grasp_m, [0.6, 0.1, 0.055], atol=1e-12)  # 3 cm above the centre
    np.testing.assert_allclose(envelopes["top_0"].launch_m, [0.6, 0.1, 0.205], atol=1e-12)
    # the grasp frame turns with the object: top_0's palm-down frame, yawed 90 degrees
    turned = (Rotation.from_quat(YAW_90) * Rotation.from_quat(cube.grasp("top_0").orientation)).as_quat()
    assert abs(np.dot(envelopes["top_0"].orientation_xyzw, turned)) == pytest.approx(1.0)


def test_envelopes_launch_from_the_grasps_launch_points_to_the_bit():
    cube = load_object("cube_50mm")
    for envelope, grasp in zip(world_envelopes(cube.grasps, (0.0, 0.0, 0.0), IDENTITY), cube.grasps):
        assert envelope.launch_m == grasp.launch_point_m and envelope.grasp_m == grasp.position_m
        assert envelope.orientation_xyzw == tuple(grasp.orientation)
