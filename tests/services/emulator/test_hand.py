import pytest

from services.emulator.hand import (
    MODE_IDLE,
    MODE_POSITION,
    MODE_VELOCITY,
    BarrettHand,
    Drive,
    FingerReading,
    HandParams,
    JointDrive,
)

P = HandParams()
FREE = FingerReading(inner_rad=1.0, outer_rad=1.0 / 3.0, inner_load_nm=0.05)
BLOCKED = FingerReading(inner_rad=1.0, outer_rad=1.0 / 3.0, inner_load_nm=1.1)


def closing_hand(effort: float = 1.0, speed: float = 2.0) -> BarrettHand:
    hand = BarrettHand(P)
    hand.command([MODE_VELOCITY] * 3 + [MODE_IDLE], [speed] * 3 + [0.0], [effort] * 4)
    return hand


def test_a_free_closing_finger_drives_the_inner_link_and_couples_the_outer_at_a_third():
    inner, outer = closing_hand().finger_drives(0, FREE)
    assert inner == JointDrive(Drive.VELOCITY, 2.0, P.finger_torque_nm)
    assert outer.kind == Drive.POSITION and outer.target == pytest.approx(1.0 / 3.0)


def test_a_blocked_inner_link_slips_the_clutch_and_the_outer_link_closes_alone():
    hand = closing_hand()
    inner, outer = hand.finger_drives(1, BLOCKED)
    assert hand.breakaway == [False, True, False]
    # the inner link keeps pressing with the clutch's slip torque; the outer link closes alone
    assert inner == JointDrive(Drive.VELOCITY, 2.0, P.breakaway_fraction * P.finger_torque_nm)
    assert outer == JointDrive(Drive.VELOCITY, pytest.approx(2.0 / 3.0), P.finger_torque_nm)
    # it stays broken away while closing, even once the inner load drops
    hand.finger_drives(1, FREE)
    assert hand.breakaway[1]


def test_opening_re_engages_the_clutch():
    hand = closing_hand()
    hand.finger_drives(0, BLOCKED)
    hand.command([MODE_VELOCITY] * 3 + [MODE_IDLE], [-1.0] * 3 + [0.0], [1.0] * 4)
    inner, outer = hand.finger_drives(0, FREE)
    assert not hand.breakaway[0]
    assert inner.target == -1.0 and outer.kind == Drive.POSITION


def test_at_half_effort_the_motor_stalls_before_the_clutch_slips():
    hand = closing_hand(effort=0.4)
    stalled = FingerReading(inner_rad=1.0, outer_rad=1.0 / 3.0, inner_load_nm=0.4 * P.finger_torque_nm)
    hand.finger_drives(0, stalled)
    assert not hand.breakaway[0]


def test_position_mode_moves_toward_the_target_at_most_at_full_speed_and_limits_stop_the_motor():
    hand = BarrettHand(P)
    hand.command([MODE_POSITION] * 4, [1.2, 0.0, 2.443, 3.0], [1.0] * 4)
    assert hand.finger_drives(0, FREE)[0].target == pytest.approx(P.position_gain_1_s * 0.2)
    assert hand.finger_drives(1, FREE)[0].target == -P.finger_speed_rad_s
    at_limit = FingerReading(inner_rad=2.443, outer_rad=0.8, inner_load_nm=0.0)
    assert hand.finger_drives(2, at_limit)[0] == JointDrive(Drive.VELOCITY, 0.0, P.hold_torque_nm)
    assert hand.spread_drive(0.5).target == P.spread_speed_rad_s


def test_an_idle_hand_holds_every_joint():
    hand = BarrettHand(P)
    inner, outer = hand.finger_drives(0, FREE)
    assert inner == JointDrive(Drive.VELOCITY, 0.0, P.hold_torque_nm)
    assert hand.spread_drive(1.0) == JointDrive(Drive.VELOCITY, 0.0, P.hold_torque_nm)
