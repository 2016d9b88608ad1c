"""Maximum-entropy goal inference against values worked out by hand."""

import math

import numpy as np
import pytest

from services.assist.intent import goal_posterior

START = np.zeros(3)
GOALS = np.array([[0.2, 0.0, 0.0], [0.0, 0.2, 0.0]])


def test_the_posterior_of_two_goals_by_hand():
    # E = (0.1, 0, 0), beta = 10: goal 1, -(0.1 + 0.1) + 0.2 = 0; goal 2, -(0.1 + sqrt(0.05)) + 0.2 = -0.12361
    posterior = goal_posterior(START, np.array([0.1, 0.0, 0.0]), GOALS, cost_per_m=10.0)
    other = math.exp(-10.0 * (0.1 + math.sqrt(0.05) - 0.2))
    np.testing.assert_allclose(posterior, [1.0 / (1.0 + other), other / (1.0 + other)])
    assert posterior[0] == pytest.approx(0.77488, abs=1e-5)


def test_at_the_start_the_posterior_is_the_prior():
    np.testing.assert_allclose(goal_posterior(START, START, GOALS, 10.0), [0.5, 0.5])
    np.testing.assert_allclose(goal_posterior(START, START, GOALS, 10.0, prior=np.array([0.8, 0.2])), [0.8, 0.2])


def test_a_far_away_trajectory_neither_overflows_nor_loses_the_ranking():
    posterior = goal_posterior(START, np.array([50.0, 0.0, 0.0]), GOALS, cost_per_m=1e3)
    assert np.all(np.isfinite(posterior)) and posterior.sum() == pytest.approx(1.0)
    assert posterior[0] > posterior[1]


def test_no_goals_no_posterior():
    assert goal_posterior(START, START, np.zeros((0, 3)), 10.0).shape == (0,)
