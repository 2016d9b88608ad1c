import numpy as np

from ait.bci.encoding import VELOCITY_SCALE
from ait.bci.population import SUBJECT_1, SUBJECT_2, Population, rates_hz, session, threshold_crossings


def test_profiles_match_the_paper():
    assert (SUBJECT_1.n_channels, SUBJECT_1.bin_s, SUBJECT_1.smoothing_window_s) == (192, 0.030, 0.450)
    assert (SUBJECT_2.n_channels, SUBJECT_2.bin_s, SUBJECT_2.smoothing_window_s) == (384, 0.020, 0.440)
    assert SUBJECT_1.dead_fraction > SUBJECT_2.dead_fraction
    assert SUBJECT_1.modulation_hz.median < SUBJECT_2.modulation_hz.median


def test_the_seed_is_the_implant():
    a, b = (Population.from_profile(SUBJECT_2, np.random.default_rng(SUBJECT_2.seed)) for _ in range(2))
    np.testing.assert_array_equal(a.modulation_hz, b.modulation_hz)
    assert 0.02 < 1 - a.alive.mean() < 0.08


def test_rates_are_tuned_floored_at_zero_and_dead_channels_silent():
    population = Population.from_profile(SUBJECT_1, np.random.default_rng(1))
    preferred = population.modulation_hz[0] / np.linalg.norm(population.modulation_hz[0])
    toward, away = (rates_hz(population, sign * 10 * preferred * VELOCITY_SCALE)[0] for sign in (1, -1))
    if population.alive[0]:
        assert toward > population.baselines_hz[0] and away == 0.0
    counts = threshold_crossings(population, np.zeros((500, 4)), SUBJECT_1.bin_s, np.random.default_rng(2))
    assert counts.dtype.kind == "i" and counts.min() >= 0
    np.testing.assert_array_equal(counts[:, ~population.alive], 0)
    alive_mean = counts[:, population.alive].mean(axis=0)
    expected = population.baselines_hz[population.alive] * SUBJECT_1.bin_s
    assert abs(np.mean(alive_mean / expected) - 1) < 0.05  # the gamma factor keeps the mean


def test_a_new_session_drifts_but_keeps_the_implant():
    population = Population.from_profile(SUBJECT_2, np.random.default_rng(3))
    today = session(population, np.random.default_rng(4))
    drift = np.log(today.baselines_hz / population.baselines_hz)
    assert 0.05 < np.std(drift) < 0.15
    cosine = np.sum(today.modulation_hz * population.modulation_hz, axis=1) / (
        np.linalg.norm(today.modulation_hz, axis=1) * np.linalg.norm(population.modulation_hz, axis=1))
    assert 0.95 < np.mean(cosine) < 1.0
    assert np.all(today.alive <= population.alive) and today.alive.sum() < population.alive.sum()
