"""What HAND_STATE says about a grip."""

from ait import msgs
from ait.robot.grip import fingers_gripping, holds


def hand(utime_s: float, inner, pad_force) -> msgs.hand_state_t:
    state = msgs.hand_state_t()
    state.utime, state.inner, state.pad_force = round(utime_s * 1e6), list(inner), list(pad_force)
    return state


def test_a_pressing_finger_grips_once_it_has_stopped_closing():
    before = hand(1.0, (1.00, 1.00, 0.0), (0.0, 0.0, 0.0, 0.0))
    sweeping = hand(1.02, (1.04, 1.00, 0.0), (0.0, 5.0, 5.0, 0.0))  # F1 at 2 rad/s, F2 stopped
    assert fingers_gripping(sweeping, before, contact_n=1.0, stall_rad_s=0.3) == 1
    stopped = hand(1.02, (1.005, 1.00, 0.0), (0.0, 5.0, 5.0, 0.0))  # F1 at 0.25 rad/s
    assert fingers_gripping(stopped, before, contact_n=1.0, stall_rad_s=0.3) == 2
    assert fingers_gripping(stopped, before, contact_n=6.0, stall_rad_s=0.3) == 0


def test_without_an_earlier_reading_every_pressing_finger_grips():
    now = hand(1.0, (1.0, 1.0, 1.0), (9.0, 5.0, 0.5, 5.0))
    assert fingers_gripping(now, None, contact_n=1.0, stall_rad_s=0.3) == 2
    assert fingers_gripping(now, now, contact_n=1.0, stall_rad_s=0.3) == 2


def test_a_grip_begins_when_the_fingers_stop_and_lasts_while_they_press():
    before = hand(1.0, (1.70, 1.70, 0.0), (0.0, 9.0, 9.0, 0.0))
    slipping = hand(1.02, (1.70, 1.76, 0.0), (0.0, 9.0, 9.0, 0.0))  # F2 closing at 3 rad/s
    assert not holds(slipping, before, held=False, contact_n=1.0, stall_rad_s=0.3, grip_fingers=2)
    assert holds(slipping, before, held=True, contact_n=1.0, stall_rad_s=0.3, grip_fingers=2)
    let_go = hand(1.02, (1.70, 1.76, 0.0), (0.0, 9.0, 0.0, 0.0))
    assert not holds(let_go, before, held=True, contact_n=1.0, stall_rad_s=0.3, grip_fingers=2)
