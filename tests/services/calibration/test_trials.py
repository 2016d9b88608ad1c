"""The calibration's trials: targets on the shell, out and back, ortho-impedance in normalised units."""

import numpy as np
import pytest

from ait.bci.intention import ReachTask
from services.calibration.trials import Trial, arrived, assisted, ideal_velocity, out_and_back, shell_target

CENTRE_M = np.array([0.52, 0.0, 0.40])


def test_targets_lie_on_the_shell_in_every_direction():
    rng = np.random.default_rng(1)
    targets = np.array([shell_target(CENTRE_M, 0.05, 0.15, rng) for _ in range(500)])
    radii = np.linalg.norm(targets - CENTRE_M, axis=1)
    assert radii.min() >= 0.05 and radii.max() <= 0.15
    assert np.all(np.abs(np.mean(targets - CENTRE_M, axis=0)) < 0.01), "no direction preferred"


def test_trials_go_out_and_back_to_the_centre():
    trials = out_and_back(CENTRE_M, 5, 0.05, 0.15, np.random.default_rng(2), random_apertures=True)
    assert [t.out for t in trials] == [True, False] * 5
    assert all(np.array_equal(t.target_m, CENTRE_M) and t.aperture == 0.5 for t in trials[1::2])
    assert {t.aperture for t in trials[::2]} <= {0.0, 1.0}
    reaching = out_and_back(CENTRE_M, 5, 0.05, 0.15, np.random.default_rng(2), random_apertures=False)
    assert {t.aperture for t in reaching} == {0.0}, "a reach keeps the hand open"


def test_the_ideal_velocity_points_at_the_target_and_opens_the_hand():
    trial = Trial(CENTRE_M + [0.1, 0.0, 0.0], 0.0, out=True)
    ideal = ideal_velocity(ReachTask(), CENTRE_M, 1.0, trial)
    assert ideal == pytest.approx([0.15, 0.0, 0.0, -1.0])
    assert ideal_velocity(ReachTask(), trial.target_m, 0.0, trial) == pytest.approx(np.zeros(4))


def test_ortho_impedance_removes_the_off_target_part_in_normalised_units():
    ideal = np.array([0.15, 0.0, 0.0, 0.0])
    decoded = np.array([0.1, 0.05, 0.0, 0.5])
    assert assisted(decoded, ideal, 0.0) == pytest.approx(decoded)
    assert assisted(decoded, ideal, 1.0) == pytest.approx([0.1, 0.0, 0.0, 0.0])
    assert assisted(decoded, ideal, 0.7) == pytest.approx([0.1, 0.015, 0.0, 0.15])
    # 0.15 m/s of translation weighs as much as a full-speed grasp: opening at full speed while
    # moving at 0.15 m/s is 45 degrees off a pure translation, so half of it is kept
    half = assisted(np.array([0.15, 0.0, 0.0, -1.0]), np.array([0.15, 0.0, 0.0, 0.0]), 0.5)
    assert half == pytest.approx([0.15, 0.0, 0.0, -0.5])


def test_arrival_asks_for_the_position_and_the_aperture():
    trial = Trial(CENTRE_M, 1.0, out=False)
    assert arrived(CENTRE_M + [0.02, 0.0, 0.0], 0.9, trial, within_m=0.03, aperture_within=0.15)
    assert not arrived(CENTRE_M + [0.04, 0.0, 0.0], 0.9, trial, within_m=0.03, aperture_within=0.15)
    assert not arrived(CENTRE_M, 0.5, trial, within_m=0.03, aperture_within=0.15)
    assert arrived(CENTRE_M, 0.5, trial, within_m=0.03, aperture_within=np.inf)
