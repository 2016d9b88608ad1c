"""Keys and sticks to 4-D commands, against values worked out by hand."""

import math

import pytest

from services.teleop.mapping import Command, GamepadLayout, command_from_gamepad, command_from_keys, deadband

SPEED = 0.2  # m/s
XBOX = GamepadLayout(axes=(1, 0, 4), signs=(-1.0, -1.0, -1.0), close_button=5, open_button=4)
REST_AXES = (0.0,) * 6
NO_BUTTONS = (False,) * 11


def keys(*held: str, speed=SPEED, grasp_speed=1.0, fine_scale=0.25) -> Command:
    return command_from_keys(frozenset(held), speed, grasp_speed, fine_scale)


@pytest.mark.parametrize("held, velocity", [
    ((), (0.0, 0.0, 0.0)),
    (("w",), (0.2, 0.0, 0.0)),
    (("s",), (-0.2, 0.0, 0.0)),
    (("a",), (0.0, 0.2, 0.0)),
    (("right",), (0.0, -0.2, 0.0)),
    (("r",), (0.0, 0.0, 0.2)),
    (("page down",), (0.0, 0.0, -0.2)),
    (("w", "s"), (0.0, 0.0, 0.0)),
    (("w", "up"), (0.2, 0.0, 0.0)),
    (("x", "space"), (0.0, 0.0, 0.0)),
], ids=["none", "w", "s", "a", "right", "r", "page down", "opposite", "aliases", "unbound"])
def test_each_held_key_moves_along_its_axis_at_the_speed(held, velocity):
    assert keys(*held) == Command(velocity, 0.0)


def test_a_diagonal_keeps_the_speed():
    assert keys("w", "a").velocity_m_s == pytest.approx((0.2 / math.sqrt(2), 0.2 / math.sqrt(2), 0.0))
    assert keys("w", "a", "r").velocity_m_s == pytest.approx((0.2 / math.sqrt(3),) * 3)


def test_shift_slows_to_the_fine_scale():
    assert keys("w", "left shift").velocity_m_s == pytest.approx((0.05, 0.0, 0.0))
    assert keys("d", "right shift").velocity_m_s == pytest.approx((0.0, -0.05, 0.0))


@pytest.mark.parametrize("held, grasp", [(("e",), 0.5), (("q",), -0.5), (("e", "q"), 0.0), (("e", "w"), 0.5)])
def test_e_closes_and_q_opens_at_the_grasp_speed(held, grasp):
    assert keys(*held, grasp_speed=0.5).grasp == grasp


@pytest.mark.parametrize("value, expected", [
    (0.0, 0.0), (0.05, 0.0), (0.1, 0.0), (-0.1, 0.0), (0.55, 0.5), (-0.55, -0.5), (1.0, 1.0), (-1.0, -1.0),
    (-1.00003, -1.0),
], ids=["rest", "inside", "edge", "-edge", "half", "-half", "full", "-full", "beyond"])
def test_the_deadband_removes_rest_noise_and_still_reaches_full_scale(value, expected):
    assert deadband(value, 0.1) == pytest.approx(expected)


def gamepad(axes: dict[int, float] | None = None, pressed: tuple[int, ...] = (), deadzone=0.1) -> Command:
    state = [0.0] * 6
    for index, value in (axes or {}).items():
        state[index] = value
    buttons = tuple(i in pressed for i in range(11))
    return command_from_gamepad(state, buttons, XBOX, deadzone, SPEED, grasp_speed=1.0)


def test_a_resting_pad_sends_zero():
    assert command_from_gamepad(REST_AXES, NO_BUTTONS, XBOX, 0.1, SPEED, 1.0) == Command((0.0, 0.0, 0.0), 0.0)
    assert gamepad({0: 0.08, 1: -0.09, 4: 0.1}) == Command((0.0, 0.0, 0.0), 0.0)


def test_stick_up_and_left_move_toward_the_table_and_to_the_robots_left():
    # left stick half up (SDL: -0.55 past a 0.1 dead zone is 0.5 of the range), right stick half down
    assert gamepad({1: -0.55, 4: 0.55}).velocity_m_s == pytest.approx((0.1, 0.0, -0.1))
    assert gamepad({0: -0.55}).velocity_m_s == pytest.approx((0.0, 0.1, 0.0))


def test_a_full_diagonal_is_capped_at_the_speed():
    assert gamepad({0: 1.0, 1: -1.0}).velocity_m_s == pytest.approx((0.2 / math.sqrt(2), -0.2 / math.sqrt(2), 0.0))


def test_bumpers_close_and_open_the_hand():
    assert (gamepad(pressed=(5,)).grasp, gamepad(pressed=(4,)).grasp, gamepad(pressed=(4, 5)).grasp) == (1.0, -1.0, 0.0)


def test_the_layout_says_how_many_axes_and_buttons_it_needs():
    assert (XBOX.axes_needed, XBOX.buttons_needed) == (5, 6)
