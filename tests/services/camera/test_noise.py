import numpy as np
import pytest

from services.camera.noise import DepthNoise, _dropouts, noisy_depth

NOISE = DepthNoise()


def test_quantisation_steps_grow_with_the_square_of_the_range():
    for z in (1.0, 2.0):
        levels = np.unique(NOISE.quantised(np.linspace(z - 0.05, z + 0.05, 2000)))
        step = np.median(np.diff(levels))
        # dz = z^2 * subpixel / (focal * baseline): 2.87 mm at 1 m, 11.5 mm at 2 m
        assert step == pytest.approx(z ** 2 * NOISE.subpixel / (NOISE.focal_px * NOISE.baseline_m), rel=0.02)


def test_random_error_is_about_1_4_mm_at_1_m_and_grows_as_z_squared():
    rng = np.random.default_rng(0)
    quiet = DepthNoise(subpixel=1e-6, dropout=0.0)
    for z in (1.0, 2.0):
        errors = noisy_depth(np.full((200, 200), z), quiet, rng) - z
        assert errors.std() == pytest.approx(1.4e-3 * z ** 2, rel=0.05)


def test_depth_edges_out_of_range_and_random_dropouts_read_zero():
    rng = np.random.default_rng(1)
    depth = np.full((100, 100), 1.0)
    depth[:, 50:] = 1.5  # an edge between columns 49 and 50
    depth[0, 0] = 0.2  # too close
    depth[99, 99] = 6.0  # too far
    out = noisy_depth(depth, NOISE, rng)
    assert (out[:, 49:51] == 0).all()
    assert out[0, 0] == 0 and out[99, 99] == 0
    lost = (out[2:98, 2:47] == 0).mean()
    assert 0.0005 < lost < 0.005  # the 0.2 % random dropout
    flat = out[10:90, 10:40]
    assert np.abs(flat[flat > 0] - 1.0).max() < 0.01


def test_random_dropouts_are_as_many_as_the_fraction_gives_and_distinct():
    rng = np.random.default_rng(2)
    assert len(_dropouts(1000, 0.0, rng)) == 0
    assert sorted(_dropouts(1000, 1.0, rng)) == list(range(1000))
    lost = _dropouts(1_000_000, 0.002, rng)
    # binomial: 2000 expected, with a standard deviation of sqrt(1e6 * 0.002 * 0.998) = 44.7
    assert abs(len(lost) - 2000) < 5 * 44.7
    assert len(np.unique(lost)) == len(lost) and 0 <= lost.min() and lost.max() < 1_000_000
