"""File format and refusals, shared by both decoders."""

import numpy as np
import pytest

from ait.bci.decoder import BadBin, DecoderFileError
from ait.bci.encoding import VELOCITY_SCALE, fit_encoding
from ait.bci.kalman import fit_kalman
from ait.bci.ole import OleDecoder

N_CHANNELS = 16
BIN = dict(bin_s=0.03, window_s=0.45)


def _training_data():
    rng = np.random.default_rng(3)
    velocity = rng.uniform(-1, 1, (2000, 4)) * VELOCITY_SCALE
    modulation_hz = rng.normal(0, 5, (N_CHANNELS, 4))
    rates_hz = 10 + (velocity / VELOCITY_SCALE) @ modulation_hz.T + rng.normal(0, 3, (2000, N_CHANNELS))
    return rates_hz, velocity


def _ole():
    return OleDecoder.from_encoding(fit_encoding(*_training_data()), gains=(1, 2, 3, 4), **BIN)


def _kalman():
    return fit_kalman(*_training_data(), **BIN)


@pytest.fixture(params=[_ole, _kalman], ids=["ole", "kalman"])
def decoder(request):
    return request.param()


def test_save_load_round_trip_decodes_the_same(decoder, tmp_path):
    path = tmp_path / "decoder.npz"
    decoder.save(path)
    loaded = type(decoder).load(path, N_CHANNELS)
    counts = np.random.default_rng(4).poisson(0.3, (50, N_CHANNELS))
    np.testing.assert_allclose([loaded.decode(c) for c in counts], [decoder.decode(c) for c in counts])
    np.testing.assert_array_equal(loaded.gains, decoder.gains)


def test_file_for_another_channel_count_is_refused(decoder, tmp_path):
    path = tmp_path / "decoder.npz"
    decoder.save(path)
    with pytest.raises(DecoderFileError, match="calibrated for 16 channels, but the incoming bins have 384"):
        type(decoder).load(path, 384)


def test_file_of_the_other_kind_or_not_a_decoder_is_refused(tmp_path):
    path = tmp_path / "decoder.npz"
    _kalman().save(path)
    with pytest.raises(DecoderFileError, match="is a kalman decoder, expected ole"):
        OleDecoder.load(path, N_CHANNELS)
    path.write_text("not a decoder")
    with pytest.raises(DecoderFileError, match="not a readable decoder file"):
        OleDecoder.load(path, N_CHANNELS)
    with pytest.raises(DecoderFileError, match="not a readable decoder file"):
        OleDecoder.load(tmp_path / "missing.npz", N_CHANNELS)


def test_bins_of_the_wrong_length_or_with_impossible_counts_are_refused(decoder):
    with pytest.raises(BadBin, match=r"bin has shape \(15,\), the decoder expects \(16,\) counts"):
        decoder.decode(np.zeros(15, int))
    counts = np.zeros(N_CHANNELS, int)
    counts[[2, 9]] = -1
    with pytest.raises(BadBin, match=r"negative counts on 2 channel\(s\), first \[2, 9\]"):
        decoder.decode(counts)
    with pytest.raises(BadBin, match="not whole numbers"):
        decoder.decode(np.full(N_CHANNELS, 0.5))
