"""Arbitration against values worked out by hand, and break-away's hysteresis."""

import math

import numpy as np
import pytest

from services.assist.arbitration import BreakAway, BreakAwayParams, alpha_offset, arbitration_alpha, blend, slerp

ALPHA_MIN, SLOPE = 0.2, 10.0


def test_alpha_at_no_half_and_full_confidence():
    o = math.log(0.8 / 0.2)
    assert alpha_offset(ALPHA_MIN) == pytest.approx(o)
    assert arbitration_alpha(1.0, SLOPE, ALPHA_MIN) == pytest.approx(ALPHA_MIN), "at the grasp: alpha_min"
    assert arbitration_alpha(0.5, SLOPE, ALPHA_MIN) == pytest.approx(1.0 / (1.0 + math.exp(-5.0 + o)))
    assert arbitration_alpha(0.0, SLOPE, ALPHA_MIN) == pytest.approx(1.0 / (1.0 + math.exp(-10.0 + o)))
    assert arbitration_alpha(0.0, SLOPE, ALPHA_MIN) > 0.999


@pytest.mark.parametrize("confidence", np.linspace(-0.5, 1.5, 21))
def test_alpha_stays_within_its_bounds(confidence):
    assert ALPHA_MIN <= arbitration_alpha(confidence, SLOPE, ALPHA_MIN) <= 1.0


def test_blend_is_linear_in_position_and_slerp_in_orientation():
    identity, yaw_90 = np.array([0.0, 0.0, 0.0, 1.0]), np.array([0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)])
    position, orientation = blend(np.zeros(3), identity, np.array([1.0, 2.0, 0.0]), yaw_90, alpha=0.25)
    np.testing.assert_allclose(position, [0.25, 0.5, 0.0])
    np.testing.assert_allclose(orientation, [0.0, 0.0, math.sin(math.pi / 16), math.cos(math.pi / 16)])  # 22.5 deg


def test_slerp_takes_the_shorter_way_and_its_ends():
    identity, yaw_90 = np.array([0.0, 0.0, 0.0, 1.0]), np.array([0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)])
    np.testing.assert_allclose(slerp(identity, -yaw_90, 0.5), [0.0, 0.0, math.sin(math.pi / 8), math.cos(math.pi / 8)])
    np.testing.assert_allclose(slerp(identity, yaw_90, 0.0), identity)
    np.testing.assert_allclose(slerp(identity, identity, 0.7), identity)


def test_break_away_after_a_held_push_against_the_assistance_and_back_after_a_held_agreement():
    breakaway = BreakAway(BreakAwayParams(oppose_m_s=0.05, hold_s=0.5, rejoin_s=1.0, time_constant_s=0.1))
    toward, away = np.array([0.1, 0.0, 0.0]), np.array([-0.1, 0.02, 0.0])
    direction = np.array([1.0, 0.0, 0.0])
    states = [breakaway.update(away, direction, 0.1) for _ in range(6)]
    # the low-passed push passes 0.05 m/s in the first step ((1 - exp(-1)) 0.1), so 5 steps make 0.5 s
    assert states == [False] * 4 + [True] * 2
    assert breakaway.update(np.zeros(3), direction, 0.1), "a user who lets go keeps the state"
    states = [breakaway.update(toward, direction, 0.1) for _ in range(14)]
    first = states.index(False)
    assert all(states[:first]) and not any(states[first:])
    assert first == 9, "the low-passed velocity agrees from the first step: ten of them make the 1 s"


def test_noise_and_a_short_push_do_not_break_away():
    breakaway = BreakAway(BreakAwayParams(oppose_m_s=0.05, hold_s=0.5, time_constant_s=0.3))
    direction = np.array([1.0, 0.0, 0.0])
    rng = np.random.default_rng(0)
    for _ in range(500):  # 15 s of 0.06 m/s white noise on a still user, at 33 Hz
        assert not breakaway.update(0.06 * rng.standard_normal(3), direction, 0.03)
    for velocity in [(-0.1, 0.0, 0.0)] * 10 + [(0.1, 0.0, 0.0)] * 10:  # 0.3 s away, then back
        assert not breakaway.update(np.array(velocity), direction, 0.03)
