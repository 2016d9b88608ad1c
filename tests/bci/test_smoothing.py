import numpy as np
import pytest

from ait.bci.population import SUBJECT_1, SUBJECT_2
from ait.bci.smoothing import Smoother


def test_boxcar_is_the_moving_average_of_the_last_bins_in_hz():
    smoother = Smoother(n_channels=2, bin_s=0.1, window_s=0.3)
    bins = [[3, 0], [0, 6], [6, 3], [9, 0], [0, 0]]
    # by hand: mean of the bins so far (up to 3), divided by 0.1 s
    expected_hz = [[30, 0], [15, 30], [30, 30], [50, 30], [50, 10]]
    for counts, rate_hz in zip(bins, expected_hz):
        np.testing.assert_allclose(smoother.push(np.array(counts)), rate_hz)


def test_reset_forgets_the_past():
    smoother = Smoother(n_channels=1, bin_s=0.02, window_s=0.04)
    smoother.push(np.array([5]))
    smoother.reset()
    np.testing.assert_allclose(smoother.push(np.array([1])), [50.0])


@pytest.mark.parametrize("profile, n_bins", [(SUBJECT_1, 15), (SUBJECT_2, 22)])
def test_window_of_the_papers_profiles(profile, n_bins):
    assert Smoother(profile.n_channels, profile.bin_s, profile.smoothing_window_s).n_bins == n_bins
