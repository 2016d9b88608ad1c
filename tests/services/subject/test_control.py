import numpy as np
import pytest

from services.subject.control import ControlLaw, MotorNoise, intended_velocity

LAW = ControlLaw(gain_per_s=2.0, max_speed_m_s=0.15, damping=0.5, grasp_gain=4.0)
STILL = np.zeros(3)


def test_far_from_the_goal_the_intended_speed_is_the_ceiling_toward_it():
    u = intended_velocity(LAW, np.array([0.3, 0.4, 0.0]), None, np.zeros(3), STILL, 0.0)
    assert u == pytest.approx([0.09, 0.12, 0.0, 0.0])  # 0.15 m/s along (0.6, 0.8)


def test_near_the_goal_the_speed_is_proportional_to_the_distance():
    u = intended_velocity(LAW, np.array([0.0, 0.0, 0.05]), None, np.zeros(3), STILL, 0.0)
    assert u == pytest.approx([0.0, 0.0, 0.1, 0.0])  # 2 /s x 0.05 m


def test_the_seen_velocity_is_braked_against():
    u = intended_velocity(LAW, np.array([0.0, 0.0, 0.05]), None, np.zeros(3), np.array([0.1, 0.0, 0.2]), 0.0)
    assert u == pytest.approx([-0.05, 0.0, 0.0, 0.0])  # 0.1 toward the goal - 0.5 x seen


def test_at_the_goal_and_still_nothing_is_intended():
    assert intended_velocity(LAW, np.ones(3), 0.5, np.ones(3), STILL, 0.5) == pytest.approx(np.zeros(4))


def test_without_a_goal_position_no_translation_and_the_grasp_follows_its_goal():
    assert intended_velocity(LAW, None, 1.0, np.zeros(3), np.array([0.1, 0, 0]), 0.9) == \
        pytest.approx([0.0, 0.0, 0.0, 0.4])  # 4 x (1 - 0.9)
    assert intended_velocity(LAW, None, 0.0, np.zeros(3), STILL, 0.8)[3] == -1.0, "clipped to full speed"
    assert intended_velocity(LAW, None, None, np.zeros(3), STILL, 0.8)[3] == 0.0


def test_motor_noise_grows_with_the_command_and_is_seeded():
    def spread(intention, seed=0):
        noise = MotorNoise(signal_fraction=0.3, slow_std=0.0, slow_time_constant_s=0.5, bin_s=0.02,
                           rng=np.random.default_rng(seed))
        return np.std([noise(intention) - intention for _ in range(4000)], axis=0)

    assert spread(np.zeros(4)) == pytest.approx(np.zeros(4))
    fast = spread(np.array([0.15, 0.0, 0.0, 0.0]))  # |u| = 1: std 0.3 x (0.15 m/s, ..., 1)
    assert fast == pytest.approx([0.045, 0.045, 0.045, 0.3], rel=0.05)
    first, again = (MotorNoise(0.3, 0.25, 0.5, 0.02, np.random.default_rng(7)) for _ in range(2))
    assert np.array_equal(first(np.ones(4)), again(np.ones(4)))


def test_slow_noise_wanders_with_its_std_and_time_constant():
    noise = MotorNoise(signal_fraction=0.0, slow_std=0.2, slow_time_constant_s=0.5, bin_s=0.02,
                       rng=np.random.default_rng(1))
    samples = np.array([noise(np.zeros(4)) for _ in range(50_000)]) / np.array([0.15, 0.15, 0.15, 1.0])
    assert samples.std(axis=0) == pytest.approx([0.2] * 4, rel=0.1)
    lag = round(0.5 / 0.02)
    correlation = np.corrcoef(samples[:-lag, 0], samples[lag:, 0])[0, 1]
    assert correlation == pytest.approx(np.exp(-1), abs=0.08), "one time constant apart: 1/e"
