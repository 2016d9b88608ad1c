import numpy as np
import pytest

from services.emulator.safety import ACTIVE, FAULT_TIMEOUT, FAULT_TORQUE, FAULT_VELOCITY, IDLE, Safety, SafetyLimits

LIMITS = SafetyLimits(velocity_rad_s=np.array([0.75, 0.75, 2.0, 2.0, 2.5, 2.5, 2.5]),
                      torque_nm=np.array([25.0, 20, 15, 15, 5, 5, 5]), torque_fault_factor=3.0,
                      watchdog_s=0.05, damping_nm_s=np.full(7, 2.0))
STILL = np.zeros(7)
MS = 1000


@pytest.fixture
def safety():
    return Safety(LIMITS)


def test_idle_until_the_first_command_then_active(safety):
    assert safety.state == IDLE
    safety.on_command(0, np.ones(7), reset=False)
    assert safety.state == ACTIVE


def test_torques_are_clipped_when_active_and_damping_otherwise(safety):
    velocity = np.full(7, 0.5)
    idle = safety.motor_output(np.full(7, 10.0), velocity)
    assert idle.shorted
    np.testing.assert_allclose(idle.torque_nm, np.full(7, -1.0))
    safety.on_command(0, np.full(7, 10.0), reset=False)
    active = safety.motor_output(np.full(7, 30.0), velocity)
    assert not active.shorted
    np.testing.assert_allclose(active.torque_nm, [25, 20, 15, 15, 5, 5, 5])
    np.testing.assert_allclose(safety.motor_output(np.full(7, -30.0), velocity).torque_nm,
                               [-25, -20, -15, -15, -5, -5, -5])


def test_the_watchdog_faults_after_50_ms_without_a_command(safety):
    safety.on_command(0, STILL, reset=False)
    safety.check(50 * MS, STILL)
    assert safety.state == ACTIVE
    safety.check(51 * MS, STILL)
    assert safety.state == FAULT_TIMEOUT
    assert "no WAM_COMMAND for 51 ms" in safety.reason
    safety.on_command(60 * MS, STILL, reset=False)  # commands alone do not clear a fault
    assert safety.state == FAULT_TIMEOUT


def test_over_speed_faults_and_names_the_joint(safety):
    safety.on_command(0, STILL, reset=False)
    safety.check(1 * MS, np.array([0, 0.8, 0, 0, 0, 0, 0]))
    assert safety.state == FAULT_VELOCITY
    assert safety.reason == "J2 at 0.80 rad/s (limit 0.75)"
    np.testing.assert_allclose(safety.motor_output(np.full(7, 5.0), np.full(7, 1.0)).torque_nm, np.full(7, -2.0))


def test_a_command_far_beyond_the_torque_limit_faults(safety):
    safety.on_command(0, np.array([0, 0, 0, 0, 16.0, 0, 0]), reset=False)
    assert safety.state == FAULT_TORQUE
    assert safety.reason.startswith("J5 commanded 16.0 N m")


def test_a_reset_clears_a_fault_and_the_next_command_activates(safety):
    safety.on_command(0, STILL, reset=False)
    safety.check(100 * MS, STILL)
    safety.on_command(101 * MS, STILL, reset=True)
    assert (safety.state, safety.reason) == (IDLE, "")
    safety.on_command(102 * MS, STILL, reset=False)
    assert safety.state == ACTIVE
