"""Bins of a simulated implant for the decoder's tests, and what the tests read back."""

from collections.abc import Iterator

import numpy as np

from ait import msgs
from ait.bci.population import SUBJECT_1, Population, session, threshold_crossings
from ait.runtime import Lockstep

PROFILE = SUBJECT_1
BIN_US = round(PROFILE.bin_s * 1e6)


def neural_bins(index: int, end_utime: int, counts: np.ndarray) -> msgs.neural_bins_t:
    msg = msgs.neural_bins_t()
    msg.utime, msg.bin_index = end_utime, index
    msg.bin_width_us, msg.bin_start_utime = BIN_US, end_utime - BIN_US
    msg.num_channels = counts.size
    msg.counts = counts.astype("<i2").tobytes()
    msg.counts_size = len(msg.counts)
    return msg


def session_counts(profile, velocity_m_s, n_bins: int, seed: int = 0) -> Iterator[np.ndarray]:
    """Counts of ``n_bins`` bins of a new session of ``profile``'s implant, intending ``velocity_m_s``."""
    rng = np.random.default_rng(seed)
    population = session(Population.from_profile(profile, np.random.default_rng(profile.seed)), rng)
    for _ in range(n_bins):
        yield threshold_crossings(population, np.asarray(velocity_m_s), profile.bin_s, rng)


def publish_bins(sim: Lockstep, profile, velocity_m_s, n_bins: int, seed: int = 0) -> None:
    """Those bins on the lockstep bus, at the bin rate."""
    sim.start()
    for index, counts in enumerate(session_counts(profile, velocity_m_s, n_bins, seed)):
        sim.run_until(sim.now + BIN_US)
        sim.publish("NEURAL_BINS", neural_bins(index, sim.now, counts))


def collect(sim: Lockstep, channel: str, msg_type) -> list:
    received = []
    sim.tap(channel, lambda channel, data, now: received.append(msg_type.decode(data)))
    return received


def metrics(beat: msgs.heartbeat_t) -> dict[str, float]:
    return dict(zip(beat.metric_names, beat.metric_values))
