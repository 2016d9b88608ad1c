"""Hand assistance, state by state."""

import math

import numpy as np
import pytest

from ait import msgs
from ait.model_library.objects import load_object
from services.assist.hand_assist import HandAssist, HandAssistParams, preset_of

Status, Target = msgs.assist_status_t, msgs.servo_target_t
GRASP = load_object("cube_50mm").grasps[0]
DT = 0.02


def test_outside_an_envelope_the_user_drives_the_hand():
    hand = HandAssist()
    action = hand.update(0.6, None, np.inf, holding=False, hand_open=True, dt=DT)
    assert (action.state, action.mode, action.velocity) == (Status.HAND_USER, Target.HAND_VELOCITY, 0.6)


def test_entering_the_envelope_preshapes_and_an_early_close_is_suppressed():
    hand = HandAssist(HandAssistParams(close_distance_m=0.02))
    action = hand.update(0.0, GRASP, 0.1, holding=False, hand_open=True, dt=DT)
    assert (action.state, action.mode, action.preset) == (Status.HAND_PRESHAPE, Target.HAND_PRESET, preset_of(GRASP))
    action = hand.update(0.8, GRASP, 0.03, holding=False, hand_open=True, dt=DT)
    assert (action.state, action.mode) == (Status.HAND_CLOSE_SUPPRESSED, Target.HAND_PRESET)
    action = hand.update(0.8, GRASP, 0.015, holding=False, hand_open=True, dt=DT)
    assert (action.state, action.mode, action.velocity) == (Status.HAND_USER, Target.HAND_VELOCITY, 0.8), \
        "near the grasp pose the close goes through"


def test_a_grasp_with_a_tolerance_tighter_than_the_close_distance_waits_until_within_it():
    """The small cube's pinch holds from about 1 cm off its pose: the close waits for 1 cm, not 2."""
    pinch = load_object("cube_25mm").grasps[0]
    assert pinch.tolerance_m == 0.01 and math.isinf(GRASP.tolerance_m)
    hand = HandAssist(HandAssistParams(close_distance_m=0.02))
    hand.update(0.0, pinch, 0.1, holding=False, hand_open=True, dt=DT)
    assert hand.update(0.8, pinch, 0.015, holding=False, hand_open=True, dt=DT).state == Status.HAND_CLOSE_SUPPRESSED
    assert hand.update(0.8, pinch, 0.009, holding=False, hand_open=True, dt=DT).state == Status.HAND_USER


def test_holding_squeezes_through_brief_open_swings_and_releases_on_a_held_open():
    params = HandAssistParams(release_threshold=0.4, release_time_constant_s=0.3)
    hand = HandAssist(params)
    hand.update(0.0, GRASP, 0.1, holding=False, hand_open=True, dt=DT)  # preshape: the grasp's squeeze noted
    action = hand.update(0.5, GRASP, 0.01, holding=True, hand_open=False, dt=DT)
    assert (action.state, action.mode, action.squeeze) == (Status.HAND_SQUEEZE, Target.HAND_SQUEEZE, GRASP.squeeze)
    for _ in range(5):  # 0.1 s of full open: the filtered signal reaches 1 - exp(-0.1 / 0.3) = 0.28
        action = hand.update(-1.0, None, np.inf, holding=True, hand_open=False, dt=DT)
    assert action.state == Status.HAND_SQUEEZE and hand.open_signal == pytest.approx(1 - math.exp(-0.1 / 0.3))
    for _ in range(20):  # decays again
        hand.update(0.0, None, np.inf, holding=True, hand_open=False, dt=DT)
    steps = 0
    while action.state != Status.HAND_RELEASE:
        action = hand.update(-1.0, None, np.inf, holding=True, hand_open=False, dt=DT)
        steps += 1
    assert action.mode == Target.HAND_VELOCITY and action.velocity == -1.0
    assert 7 <= steps <= 9, "about -0.3 ln(0.6) = 0.15 s of a held open signal"
    action = hand.update(0.0, None, np.inf, holding=False, hand_open=False, dt=DT)
    assert action.state == Status.HAND_RELEASE, "opens until the hand is open"
    action = hand.update(0.0, None, np.inf, holding=False, hand_open=True, dt=DT)
    assert action.state == Status.HAND_USER and hand.just_released


def test_an_object_lost_from_the_hand_gives_the_hand_back():
    hand = HandAssist()
    hand.update(0.5, None, np.inf, holding=True, hand_open=False, dt=DT)
    action = hand.update(0.0, None, np.inf, holding=False, hand_open=False, dt=DT)
    assert action.state == Status.HAND_USER and not hand.just_released


def test_a_close_gone_through_keeps_the_hand_the_users_through_a_pause_until_a_deliberate_open():
    """Back to the preshape at the first pause, the fingers let go of a ball they had just caged."""
    hand = HandAssist(HandAssistParams(close_distance_m=0.02, release_threshold=0.4, release_time_constant_s=0.3))
    hand.update(0.8, GRASP, 0.01, holding=False, hand_open=True, dt=DT)
    for grasp_velocity in (0.1, 0.0, -0.3, 0.1):  # a pause and a brief swing toward open
        action = hand.update(grasp_velocity, GRASP, 0.01, holding=False, hand_open=False, dt=DT)
        assert (action.state, action.velocity) == (Status.HAND_USER, grasp_velocity)
    for _ in range(25):  # 0.5 s of full open: the filtered signal passes 0.4
        action = hand.update(-1.0, GRASP, 0.01, holding=False, hand_open=False, dt=DT)
    assert (action.state, action.mode) == (Status.HAND_PRESHAPE, Target.HAND_PRESET)
    hand.update(0.8, GRASP, 0.01, holding=False, hand_open=True, dt=DT)
    action = hand.update(0.0, None, np.inf, holding=False, hand_open=True, dt=DT)  # out of the envelope
    action = hand.update(0.0, GRASP, 0.01, holding=False, hand_open=True, dt=DT)  # and back in
    assert action.state == Status.HAND_PRESHAPE


def test_a_pinch_closes_and_squeezes_with_the_thumb_left_at_its_preshape():
    pinch = load_object("cube_25mm").grasps[0]
    assert pinch.pinch and pinch.preshape.f3_rad == 0.0
    hand = HandAssist(HandAssistParams(close_distance_m=0.02))
    assert hand.update(0.0, pinch, 0.1, holding=False, hand_open=True, dt=DT).preset == preset_of(pinch)
    action = hand.update(0.8, pinch, 0.01, holding=False, hand_open=True, dt=DT)
    assert (action.mode, action.velocity, action.still) == (Target.HAND_VELOCITY, 0.8, (False, False, True))
    action = hand.update(0.8, pinch, 0.01, holding=True, hand_open=False, dt=DT)
    assert (action.mode, action.squeeze, action.still) == (Target.HAND_SQUEEZE, pinch.squeeze, (False, False, True))
    hand.update(0.0, None, np.inf, holding=False, hand_open=False, dt=DT)  # dropped, out of the envelope
    action = hand.update(0.8, None, np.inf, holding=False, hand_open=False, dt=DT)
    assert (action.mode, action.still) == (Target.HAND_VELOCITY, (False, False, True)), \
        "F1 and F2 still face each other: the thumb stays out of the user's own close"
    action = hand.update(0.0, GRASP, 0.1, holding=False, hand_open=True, dt=DT)
    hand.update(0.8, GRASP, 0.01, holding=False, hand_open=True, dt=DT)
    assert hand.update(0.8, GRASP, 0.01, holding=False, hand_open=True, dt=DT).still == (False, False, False), \
        "the next preshape brings the thumb back"


def test_a_pinch_is_held_by_position_a_little_past_its_fingers_mean_angle_at_the_grip():
    """Pressed with equal torques, the pinched cube drifts along the pinch until it squirts out; held
    to one angle, the finger pushed back past it pushes the cube back."""
    pinch = load_object("cube_25mm").grasps[0]
    spread = pinch.preshape.spread_rad
    hand = HandAssist(HandAssistParams(close_distance_m=0.02, pinch_hold_rad=0.05))
    hand.update(0.0, pinch, 0.1, holding=False, hand_open=True, dt=DT)  # preshape
    hand.update(0.8, pinch, 0.01, holding=False, hand_open=True, dt=DT)  # the close goes through
    action = hand.update(0.8, pinch, 0.01, holding=True, hand_open=False, dt=DT, inner_rad=(1.7, 1.8, 0.0))
    assert (action.state, action.mode) == (Status.HAND_SQUEEZE, Target.HAND_PRESET)
    assert action.preset == pytest.approx((1.8, 1.8, 0.0, spread))
    action = hand.update(0.0, None, np.inf, holding=True, hand_open=False, dt=DT, inner_rad=(1.6, 1.9, 0.0))
    assert action.preset == pytest.approx((1.8, 1.8, 0.0, spread)), "the hold is the grip's, not the drift's"
    for _ in range(30):  # a deliberate open releases it as any grasp
        action = hand.update(-1.0, None, np.inf, holding=True, hand_open=False, dt=DT, inner_rad=(1.6, 1.9, 0.0))
    assert (action.state, action.mode) == (Status.HAND_RELEASE, Target.HAND_VELOCITY)
    other = HandAssist()
    other.update(0.0, GRASP, 0.1, holding=False, hand_open=True, dt=DT)
    action = other.update(0.8, GRASP, 0.01, holding=True, hand_open=False, dt=DT, inner_rad=(1.0, 1.0, 1.0))
    assert (action.mode, action.squeeze) == (Target.HAND_SQUEEZE, GRASP.squeeze), "any other grasp: by effort"
