import numpy as np
import pytest

from ait.bci.encoding import VELOCITY_SCALE, Encoding, fit_encoding
from ait.bci.ole import OleDecoder

BIN = dict(bin_s=0.02, window_s=0.44)


def _known_encoding(rng, n_channels):
    depths_hz = rng.uniform(2.0, 12.0, n_channels)
    directions = rng.standard_normal((n_channels, 4))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return rng.uniform(5.0, 20.0, n_channels), depths_hz[:, None] * directions


def test_noise_free_fit_and_decode_recover_the_known_model_to_numerical_precision():
    rng = np.random.default_rng(0)
    baselines_hz, modulation_hz = _known_encoding(rng, 12)
    velocity = rng.uniform(-1, 1, (300, 4)) * VELOCITY_SCALE
    rates_hz = Encoding(baselines_hz, modulation_hz, np.ones(12)).predict_hz(velocity)

    fit = fit_encoding(rates_hz, velocity, ridge=0.0)
    np.testing.assert_allclose(fit.baselines_hz, baselines_hz, atol=1e-9)
    np.testing.assert_allclose(fit.modulation_hz, modulation_hz, atol=1e-9)
    assert np.all(fit.residual_var_hz2 < 1e-18)

    s = rng.uniform(0.5, 2.0, 12)  # hand-built S in the normalised space
    decoder = OleDecoder(baselines_hz, modulation_hz, s, np.ones(12, bool), **BIN)
    depth_hz = np.linalg.norm(modulation_hz, axis=1)
    p = modulation_hz / depth_hz[:, None]
    s_inv = np.diag(1 / s)
    expected = np.linalg.inv(p.T @ s_inv @ p) @ p.T @ s_inv @ np.diag(1 / depth_hz)
    np.testing.assert_allclose(decoder.matrix, expected, atol=1e-12)
    np.testing.assert_allclose(decoder.decode_rates(rates_hz), velocity, atol=1e-12)


def test_with_noise_the_fitted_decoder_is_unbiased():
    rng = np.random.default_rng(1)
    baselines_hz, modulation_hz = _known_encoding(rng, 60)
    noise_hz = rng.uniform(2.0, 6.0, 60)

    def data(n_bins):
        velocity = rng.uniform(-1, 1, (n_bins, 4)) * VELOCITY_SCALE
        truth = Encoding(baselines_hz, modulation_hz, noise_hz**2).predict_hz(velocity)
        return truth + noise_hz * rng.standard_normal(truth.shape), velocity

    decoder = OleDecoder.from_encoding(fit_encoding(*data(20_000)), **BIN)
    rates_hz, velocity = data(20_000)
    u, u_hat = velocity / VELOCITY_SCALE, decoder.decode_rates(rates_hz) / VELOCITY_SCALE
    np.testing.assert_allclose(np.mean(u_hat - u, axis=0), 0.0, atol=0.01)
    slopes = np.sum(u_hat * u, axis=0) / np.sum(u * u, axis=0)
    np.testing.assert_allclose(slopes, 1.0, atol=0.02)


def test_normalisation_and_s_weighting_by_hand():
    # Four axes need at least four channels; channels 0 and 1 both code x, channel 1 with twice
    # the depth but, in the normalised space, four times the variance.
    baselines_hz = np.array([10.0, 20.0, 5.0, 8.0, 12.0])
    modulation_hz = np.array([[2, 0, 0, 0], [4, 0, 0, 0], [0, 3, 0, 0], [0, 0, 1, 0], [0, 0, 0, 5]], float)
    s = np.array([1.0, 4.0, 1.0, 1.0, 1.0])
    decoder = OleDecoder(baselines_hz, modulation_hz, s, np.ones(5, bool), **BIN)
    rates_hz = np.array([12.0, 28.0, 11.0, 7.0, 22.0])
    z = (rates_hz - baselines_hz) / np.array([2, 4, 3, 1, 5])  # [1, 2, 2, -1, 2]
    x = (z[0] / 1 + z[1] / 4) / (1 / 1 + 1 / 4)  # S-weighted mean of the two x channels: 1.2
    np.testing.assert_allclose(decoder.decode_rates(rates_hz) / VELOCITY_SCALE, [x, 2.0, -1.0, 2.0])
    unweighted = OleDecoder(baselines_hz, modulation_hz, np.ones(5), np.ones(5, bool), **BIN)
    np.testing.assert_allclose(unweighted.decode_rates(rates_hz)[0] / VELOCITY_SCALE[0], 1.5)


def test_dead_and_excluded_channels_do_not_contribute():
    rng = np.random.default_rng(2)
    baselines_hz, modulation_hz = _known_encoding(rng, 10)
    baselines_hz[3] = 0.0  # dead: no crossings, no variance
    encoding = Encoding(baselines_hz, modulation_hz, np.where(baselines_hz > 0, 4.0, 0.0))
    excluded = np.zeros(10, bool)
    excluded[7] = True
    decoder = OleDecoder.from_encoding(encoding, used=encoding.usable(excluded=excluded), **BIN)
    assert np.all(np.isfinite(decoder.matrix))
    np.testing.assert_array_equal(decoder.matrix[:, [3, 7]], 0.0)
    assert np.count_nonzero(decoder.used) == 8


def test_channels_tuned_to_no_grasp_are_refused_with_what_to_do_not_a_singular_matrix():
    """A short calibration whose grasp label never changed fits no channel to the grasp."""
    rng = np.random.default_rng(1)
    baselines_hz, modulation_hz = _known_encoding(rng, 8)
    modulation_hz[:, 3] = 0.0
    with pytest.raises(ValueError, match="3 independent directions .* record more targets"):
        OleDecoder(baselines_hz, modulation_hz, np.ones(8), np.ones(8, bool), **BIN)
