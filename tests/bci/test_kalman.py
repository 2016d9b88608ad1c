import numpy as np

from ait.bci.encoding import VELOCITY_SCALE
from ait.bci.kalman import fit_kalman

BIN_S = 0.05
N_CHANNELS = 50


def _known_system(rng, n_bins):
    """A slowly rotating, decaying velocity observed through Poisson counts of linear rates."""
    angle = 0.1
    transition = 0.97 * np.eye(4)
    transition[:2, :2] = 0.97 * np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    u = np.zeros((n_bins, 4))
    for t in range(1, n_bins):
        u[t] = transition @ u[t - 1] + 0.1 * rng.standard_normal(4)
    modulation_hz = np.random.default_rng(0).normal(0, 8, (N_CHANNELS, 4))  # the same units each call
    counts = rng.poisson(np.maximum(20 + u @ modulation_hz.T, 0) * BIN_S)
    return counts, u * VELOCITY_SCALE, transition


def test_fits_the_dynamics_and_tracks_the_velocity():
    rng = np.random.default_rng(5)
    counts, velocity, transition = _known_system(rng, 8000)
    decoder = fit_kalman(counts / BIN_S, velocity, bin_s=BIN_S, window_s=BIN_S)
    np.testing.assert_allclose(decoder.transition, transition, atol=0.02)

    counts, velocity, _ = _known_system(rng, 2000)
    decoded = np.array([decoder.decode(c) for c in counts])
    r = [np.corrcoef(decoded[:, axis], velocity[:, axis])[0, 1] for axis in range(4)]
    assert min(r) > 0.8 and np.mean(r) > 0.88, r  # Poisson noise of 50 channels in 50 ms bins


def test_steady_state_gain_matches_the_full_filterpy_filter_once_converged():
    rng = np.random.default_rng(6)
    counts, velocity, _ = _known_system(rng, 4000)
    fast = fit_kalman(counts / BIN_S, velocity, bin_s=BIN_S, window_s=BIN_S)
    full = fit_kalman(counts / BIN_S, velocity, bin_s=BIN_S, window_s=BIN_S, steady_state=False)
    decoded = np.array([[fast.decode(c), full.decode(c)] for c in counts[:300]])
    np.testing.assert_allclose(decoded[200:, 0], decoded[200:, 1], atol=1e-9)
    assert np.max(np.abs(decoded[:5, 0] - decoded[:5, 1])) > 1e-6  # the full one starts cautious
