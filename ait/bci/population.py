"""The simulated neural population: linear (cosine) tuning to the 4-D velocity, Poisson crossings.

Each channel fires f_i = b0_i + m_i p_i . u with u the normalised velocity of
:mod:`ait.bci.encoding` (translation / 0.15 m/s, grasp as is), p_i a preferred direction uniform
on the 4-D unit sphere and m_i the modulation depth (Hz at |u| = 1). A gamma-distributed
per-bin factor on the rate (mean 1, so the tuning is kept) makes the counts over-dispersed as
real threshold crossings are (Fano factor above 1), and dead channels never cross threshold.
Sessions differ by baseline drift, a small rotation and rescaling of the tuning and a few more lost
channels.
"""

from dataclasses import dataclass, replace

import numpy as np

from ait.bci.encoding import N_AXES, normalise_velocity


@dataclass(frozen=True)
class LogNormal:
    """A positive quantity with a median and a spread (sigma of its log); rates are skewed so."""

    median: float
    sigma: float

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return self.median * np.exp(self.sigma * rng.standard_normal(n))


@dataclass(frozen=True)
class SubjectProfile:
    name: str
    n_channels: int  # 96 per Utah array
    bin_s: float
    smoothing_window_s: float
    baseline_hz: LogNormal
    modulation_hz: LogNormal  # depth at |u| = 1
    rate_cv: float  # coefficient of variation of the per-bin rate factor (tuning noise)
    dead_fraction: float  # channels without threshold crossings at all
    baseline_drift: float  # per session, sigma of the log of the baseline factor
    tuning_rotation_rad: float  # per session, std of the rotation of each preferred direction
    modulation_drift: float  # per session, sigma of the log of the depth factor
    session_dropout_fraction: float  # channels lost in a new session
    seed: int  # the implant: the same seed gives the same population


# Subject 1: two arrays implanted 2.5 years before the paper. Chronic Utah arrays lose signal over
# years (Chestek et al. 2011; Downey et al. 2018): a third of the channels without usable crossings,
# the rest with shallower tuning (median 4 Hz) and larger day-to-day changes.
# 30 ms bins, 450 ms window. Fano factor 1 + rate * bin * cv^2, ~1.4 at the median baseline.
SUBJECT_1 = SubjectProfile(
    name="subject_1", n_channels=192, bin_s=0.030, smoothing_window_s=0.450,
    baseline_hz=LogNormal(median=8.0, sigma=0.6), modulation_hz=LogNormal(median=4.0, sigma=0.6),
    rate_cv=1.3, dead_fraction=0.35,
    baseline_drift=0.15, tuning_rotation_rad=0.25, modulation_drift=0.15,
    session_dropout_fraction=0.02, seed=1)

# Subject 2: four arrays, 2 months old. Young implants record more and better-tuned units
# (Collinger et al. 2013, Wodlinger et al. 2015: most channels tuned in the first months): few dead
# channels and a median depth of 8 Hz, a per-channel SNR around 0.3 at reach speeds after the
# 440 ms smoothing. 20 ms bins; the same over-dispersion as subject 1.
SUBJECT_2 = SubjectProfile(
    name="subject_2", n_channels=384, bin_s=0.020, smoothing_window_s=0.440,
    baseline_hz=LogNormal(median=10.0, sigma=0.5), modulation_hz=LogNormal(median=10.0, sigma=0.5),
    rate_cv=1.4, dead_fraction=0.05,
    baseline_drift=0.10, tuning_rotation_rad=0.15, modulation_drift=0.10,
    session_dropout_fraction=0.01, seed=2)

PROFILES = (SUBJECT_1, SUBJECT_2)


@dataclass(frozen=True, eq=False)
class Population:
    profile: SubjectProfile
    baselines_hz: np.ndarray  # (N,)
    modulation_hz: np.ndarray  # (N, 4) = depth * preferred direction
    alive: np.ndarray  # (N,) bool

    @classmethod
    def from_profile(cls, profile: SubjectProfile, rng: np.random.Generator) -> "Population":
        n = profile.n_channels
        directions = rng.standard_normal((n, N_AXES))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        depths_hz = profile.modulation_hz.sample(rng, n)
        alive = rng.random(n) >= profile.dead_fraction
        return cls(profile, profile.baseline_hz.sample(rng, n), depths_hz[:, None] * directions, alive)


def session(population: Population, rng: np.random.Generator) -> Population:
    """The same implant on another day: drifted baselines, slightly changed tuning, a few losses."""
    p, n = population.profile, population.alive.size
    directions = _rotated(population.modulation_hz, p.tuning_rotation_rad * rng.standard_normal(n), rng)
    depth_factor = np.exp(p.modulation_drift * rng.standard_normal(n))
    return replace(population,
                   baselines_hz=population.baselines_hz * np.exp(p.baseline_drift * rng.standard_normal(n)),
                   modulation_hz=depth_factor[:, None] * directions,
                   alive=population.alive & (rng.random(n) >= p.session_dropout_fraction))


def _rotated(vectors: np.ndarray, angles_rad: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Each row turned by its angle toward a random orthogonal direction, its length kept."""
    lengths = np.linalg.norm(vectors, axis=1, keepdims=True)
    unit = vectors / lengths
    other = rng.standard_normal(vectors.shape)
    other -= np.sum(other * unit, axis=1, keepdims=True) * unit
    other /= np.linalg.norm(other, axis=1, keepdims=True)
    return lengths * (np.cos(angles_rad)[:, None] * unit + np.sin(angles_rad)[:, None] * other)


def rates_hz(population: Population, velocity: np.ndarray) -> np.ndarray:
    """(..., 4) velocity (m/s, grasp) to the (..., N) noise-free rates, floored at 0."""
    tuned_hz = population.baselines_hz + normalise_velocity(velocity) @ population.modulation_hz.T
    return np.maximum(tuned_hz, 0.0) * population.alive


def threshold_crossings(population: Population, velocity: np.ndarray, bin_s: float,
                        rng: np.random.Generator) -> np.ndarray:
    """Integer counts in one bin (or (T, N) for (T, 4) velocities): gamma-Poisson."""
    mean_hz = rates_hz(population, velocity)
    shape = population.profile.rate_cv ** -2
    return rng.poisson(mean_hz * bin_s * rng.gamma(shape, 1.0 / shape, mean_hz.shape))
