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


def hand_at(utime_s: float, fingers: int) -> msgs.hand_state_t:
    """HAND_STATE at ``utime_s`` with ``fingers`` finger pads pressing (3 N each; the palm's is the first)."""
    state = hand((0.0, *(3.0 if finger < fingers else 0.0 for finger in range(3))))
    state.utime = round(utime_s * 1e6)
    return state


def down(kg: float) -> np.ndarray:
    return np.array([0.0, 0.0, -kg * G])


def test_the_weight_comes_on_as_the_object_lifts_off_and_stays_while_held():
    payload = Payload(contact_n=1.0, grip_fingers=2, max_kg=2.0, time_constant_s=0.1)
    payload.update(hand_at(0.00, 1), down(1.0))  # one finger: no grasp yet
    assert payload.mass_kg == 0.0 and not payload.holding
    payload.update(hand_at(0.02, 2), down(0.0))  # closed, the table still under the object
    assert payload.holding and payload.mass_kg == 0.0
    payload.update(hand_at(0.04, 2), down(0.65))  # off the table: 0.65 kg, smoothed over 0.1 s
    assert payload.mass_kg == pytest.approx(0.65 * (1 - np.exp(-0.2)))
    for k in range(3, 53):  # a second carried
        payload.update(hand_at(0.02 * k, 3), down(0.65))
    assert payload.mass_kg == pytest.approx(0.65, abs=1e-3)
    np.testing.assert_allclose(payload.weight_n, [0.0, 0.0, -payload.mass_kg * G])


def test_setting_the_object_down_is_a_push_to_yield_to_not_less_payload():
    payload = Payload(contact_n=1.0, grip_fingers=2, max_kg=2.0, time_constant_s=0.1)
    payload.update(hand_at(0.0, 2), down(0.5))
    payload.update(hand_at(0.2, 2), down(0.1))  # the platform carries most of it
    assert payload.mass_kg == pytest.approx(0.5)
    payload.update(hand_at(0.22, 0), down(0.1))  # let go
    assert payload.mass_kg == 0.0 and not payload.holding
    payload.update(hand_at(0.24, 2), down(0.0))  # a new grasp starts from its own reading
    assert payload.mass_kg == 0.0


def test_a_reading_is_kept_between_no_weight_and_the_cap():
    payload = Payload(contact_n=1.0, grip_fingers=2, max_kg=2.0, time_constant_s=0.1)
    payload.update(hand_at(0.0, 3), np.array([0.0, 0.0, 5.0]))  # fingers pressed on the table
    assert payload.mass_kg == 0.0
    payload.update(hand_at(0.02, 0), np.zeros(3))
    payload.update(hand_at(0.04, 3), np.array([0.0, 0.0, -50.0]))
    assert payload.mass_kg == 2.0
