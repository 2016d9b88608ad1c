"""Two-step calibration (Collinger et al. 2013; Wodlinger et al. 2015) and its simulation.

Step 1: the arm moves itself to targets while the subject watches; the encoding model is fitted
against the ideal velocities. Step 2: the subject drives with the step-1 decoder while
ortho-impedance removes part of the off-target command, less each block; the model is refitted on
that data, again against the ideal velocities, which are the only labels a real rig has.
"""

from dataclasses import dataclass

import numpy as np

from ait.bci.decoder import Decoder
from ait.bci.encoding import N_AXES, fit_encoding
from ait.bci.intention import IntentionNoise, ReachTask
from ait.bci.ole import OleDecoder
from ait.bci.population import Population, SubjectProfile, session, threshold_crossings
from ait.bci.smoothing import Smoother

ASSISTANCE_SCHEDULE = (0.7, 0.5, 0.3)  # ortho-impedance attenuation per step-2 block


@dataclass(frozen=True, eq=False)
class Report:
    """Per-axis agreement of decoded with intended velocity (vx, vy, vz, grasp)."""

    correlation: np.ndarray
    r_squared: np.ndarray

    @property
    def mean_correlation(self) -> float:
        return float(np.mean(self.correlation))


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    step1: Report
    step2: Report
    step1_decoder: OleDecoder
    step2_decoder: OleDecoder


def fit_step(rates_hz: np.ndarray, intended: np.ndarray, *, bin_s: float, window_s: float,
             ridge: float = 1.0) -> OleDecoder:
    """The OLE decoder fitted to one step's (T, N) smoothed rates and (T, 4) intended velocities.

    The speed gains are the per-axis least-squares scale of its output onto the intended velocity:
    the smoothing lags the rates behind the intention, which flattens the fitted tuning, and the
    OLE inverts that into commands too fast by a factor of 2 to 3 that an experimenter would
    otherwise turn down by hand.
    """
    encoding = fit_encoding(rates_hz, intended, ridge)
    unit_gain = OleDecoder.from_encoding(encoding, bin_s=bin_s, window_s=window_s)
    decoded = unit_gain.decode_rates(rates_hz)
    gains = np.sum(decoded * intended, axis=0) / np.sum(decoded**2, axis=0)
    return OleDecoder.from_encoding(encoding, bin_s=bin_s, window_s=window_s, gains=gains)


def ortho_impedance(decoded: np.ndarray, ideal: np.ndarray, attenuation: float) -> np.ndarray:
    """(..., 4) commands with their part orthogonal to the ideal direction scaled by 1 - attenuation.

    Where the ideal velocity is zero every direction is off-target, so the whole command is.
    """
    decoded, ideal = np.asarray(decoded, dtype=float), np.asarray(ideal, dtype=float)
    norm2 = np.sum(ideal**2, axis=-1, keepdims=True)
    along = np.divide(np.sum(decoded * ideal, axis=-1, keepdims=True), norm2,
                      out=np.zeros_like(norm2), where=norm2 > 0) * ideal
    return along + (1.0 - attenuation) * (decoded - along)


def report(decoded: np.ndarray, intended: np.ndarray) -> Report:
    """Pearson r and R^2 (1 - SSE / SST, so gain errors count) per axis over (T, 4) arrays."""
    decoded, intended = np.asarray(decoded, dtype=float), np.asarray(intended, dtype=float)
    correlation = np.array([np.corrcoef(decoded[:, k], intended[:, k])[0, 1] for k in range(N_AXES)])
    sse = np.sum((decoded - intended) ** 2, axis=0)
    sst = np.sum((intended - intended.mean(axis=0)) ** 2, axis=0)
    return Report(correlation, 1.0 - sse / sst)


def simulate_calibration(profile: SubjectProfile, rng: np.random.Generator, task: ReachTask = ReachTask(), *,
                         step1_trials: int = 24, trials_per_block: int = 16, held_out_trials: int = 16,
                         schedule: tuple[float, ...] = ASSISTANCE_SCHEDULE) -> CalibrationResult:
    """Both steps against the profile's implant on a new session, each scored on the same held-out
    block (subject engaged, cursor on the ideal path, so both decoders see identical counts)."""
    population = session(Population.from_profile(profile, np.random.default_rng(profile.seed)), rng)
    bin_s, window_s = profile.bin_s, profile.smoothing_window_s

    def fitted(blocks: list[tuple[np.ndarray, np.ndarray]]) -> OleDecoder:
        rates_hz = np.concatenate([smoothed_hz(counts, bin_s, window_s) for counts, _ in blocks])
        return fit_step(rates_hz, np.concatenate([ideal for _, ideal in blocks]), bin_s=bin_s, window_s=window_s)

    step1 = fitted([_run_block(population, task, rng, step1_trials, engagement=task.observation_engagement)])
    step2 = fitted([_run_block(population, task, rng, trials_per_block, decoder=step1, attenuation=attenuation)
                    for attenuation in schedule])
    counts, ideal = _run_block(population, task, rng, held_out_trials)
    return CalibrationResult(report(decoded_by(step1, counts), ideal), report(decoded_by(step2, counts), ideal),
                             step1, step2)


def _run_block(population: Population, task: ReachTask, rng: np.random.Generator, n_trials: int, *,
               engagement: float = 1.0, decoder: Decoder | None = None,
               attenuation: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(T, N) counts and (T, 4) ideal velocities of a block of contiguous trials at the bin rate.

    Without a decoder the arm follows the ideal path (observation, held-out); with one, the cursor
    moves by the assisted decoded command, so the ideal velocity depends on how well it decodes.
    """
    bin_s = population.profile.bin_s
    noise = IntentionNoise(task.intention_noise, task.intention_noise_time_constant_s, bin_s, rng)
    if decoder is not None:
        decoder.reset()
    counts, ideals = [], []
    for _ in range(n_trials):
        state, target = task.start(), task.random_target(rng)
        for _ in range(round(task.trial_s / bin_s)):
            ideal = task.ideal_velocity(state, target)
            counts.append(threshold_crossings(population, engagement * ideal + noise.next(), bin_s, rng))
            ideals.append(ideal)
            command = ideal if decoder is None else ortho_impedance(decoder.decode(counts[-1]), ideal, attenuation)
            state = task.moved(state, command, bin_s)
    return np.array(counts), np.array(ideals)


def smoothed_hz(counts: np.ndarray, bin_s: float, window_s: float) -> np.ndarray:
    """(T, N) counts as the decoder sees them: smoothed rates, Hz."""
    smoother = Smoother(counts.shape[1], bin_s, window_s)
    return np.array([smoother.push(bin_counts) for bin_counts in counts])


def decoded_by(decoder: Decoder, counts: np.ndarray) -> np.ndarray:
    """(T, 4) commands of a decoder run afresh over (T, N) counts."""
    decoder.reset()
    return np.array([decoder.decode(bin_counts) for bin_counts in counts])
