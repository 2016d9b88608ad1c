"""The held object's weight, read at the grasp, as payload."""

import numpy as np
import pytest

from ait import msgs
from ait.robot.grip import fingers_touching
from services.servo.payload import Payload

G = 9.81


def hand(pad_force=(0.0, 0.0, 0.0, 0.0)) -> msgs.hand_state_t:
    state = msgs.hand_state_t()
    state.pad_force = list(pad_force)
    return state


def test_fingers_touch_by_their_pads_not_the_palm():
    assert fingers_touching(hand((5.0, 0.5, 2.0, 3.0)), 1.0) == 2


def test_the_weight_at_the_grasp_is_kept_while_held_and_dropped_when_the_hand_opens():
    payload = Payload(contact_n=1.0, grip_fingers=2, max_kg=2.0)
    payload.update(hand((0.0, 3.0, 0.0, 0.0)), np.array([0.0, 0.0, -9.81]))  # one finger: no grasp yet
    assert payload.mass_kg == 0.0
    payload.update(hand((0.0, 3.0, 3.0, 0.0)), np.array([0.1, 0.0, -0.5 * G]))
    assert payload.mass_kg == pytest.approx(0.5)
    np.testing.assert_allclose(payload.weight_n, [0.0, 0.0, -0.5 * G])
    payload.update(hand((0.0, 3.0, 3.0, 3.0)), np.array([0.0, 0.0, -3.0 * G]))  # a push on the held object
    assert payload.mass_kg == pytest.approx(0.5), "read once, at the grasp"
    payload.update(hand(), np.array([0.0, 0.0, -3.0 * G]))
    assert payload.mass_kg == 0.0 and not payload.holding


def test_a_grasp_reading_is_kept_between_no_weight_and_the_cap():
    payload = Payload(contact_n=1.0, grip_fingers=2, max_kg=2.0)
    payload.update(hand((0.0, 3.0, 3.0, 3.0)), np.array([0.0, 0.0, 5.0]))  # fingers pressed on the table
    assert payload.mass_kg == 0.0
    payload.update(hand(), np.zeros(3))
    payload.update(hand((0.0, 3.0, 3.0, 3.0)), np.array([0.0, 0.0, -50.0]))
    assert payload.mass_kg == 2.0
