#!/usr/bin/env python3
"""Measures decode time per bin for the paper's largest configuration and prints calibration reports.

Decode time: 384 channels (subject 2), one ``decode`` call per bin including the bin checks and the
smoothing, p50/p99 over the bins, for the OLE and the steady-state Kalman filter (target < 0.2 ms),
and for the full filterpy Kalman filter over fewer bins (it inverts a 384 x 384 matrix per bin).
Then the two-step calibration for both subject profiles: per-axis r and R^2 on held-out data.

Usage: python scripts/bench_decoder.py [--bins 10000] [--seed 0]
"""

import argparse
import time

import numpy as np

from ait.bci.calibration import simulate_calibration
from ait.bci.decoder import Decoder
from ait.bci.encoding import fit_encoding
from ait.bci.kalman import fit_kalman
from ait.bci.ole import OleDecoder
from ait.bci.population import PROFILES, SUBJECT_2, Population, rates_hz, threshold_crossings

AXES = ("vx", "vy", "vz", "grasp")


def decode_times_ms(decoder: Decoder, counts: np.ndarray) -> np.ndarray:
    times = np.empty(len(counts))
    for index, bin_counts in enumerate(counts):
        started = time.perf_counter()
        decoder.decode(bin_counts)
        times[index] = time.perf_counter() - started
    return 1e3 * times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bins", type=int, default=10_000)
    parser.add_argument("--full-kalman-bins", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    rng = np.random.default_rng(args.seed)
    profile = SUBJECT_2
    population = Population.from_profile(profile, np.random.default_rng(profile.seed))
    velocity = rng.uniform(-0.15, 0.15, (3000, 4))
    rates = rates_hz(population, velocity)  # the training set only has to give well-posed decoders
    kwargs = dict(bin_s=profile.bin_s, window_s=profile.smoothing_window_s)
    decoders = {"OLE": OleDecoder.from_encoding(fit_encoding(rates + rng.normal(0, 3, rates.shape), velocity),
                                                 **kwargs),
                "Kalman, steady-state": fit_kalman(rates + rng.normal(0, 3, rates.shape), velocity, **kwargs),
                "Kalman, full filterpy": fit_kalman(rates + rng.normal(0, 3, rates.shape), velocity,
                                                    steady_state=False, **kwargs)}
    counts = threshold_crossings(population, rng.uniform(-0.15, 0.15, (args.bins, 4)), profile.bin_s, rng)
    print(f"decode time per bin, {profile.n_channels} channels (target < 0.2 ms):")
    for name, decoder in decoders.items():
        n_bins = args.full_kalman_bins if "full" in name else args.bins
        times = decode_times_ms(decoder, counts[:n_bins])
        print(f"  {name:22s} p50 {np.percentile(times, 50):.4f} ms  p99 {np.percentile(times, 99):.4f} ms"
              f"  ({n_bins} bins)")

    for profile in PROFILES:
        started = time.perf_counter()
        result = simulate_calibration(profile, np.random.default_rng(args.seed))
        print(f"\ncalibration {profile.name} ({profile.n_channels} ch, {1e3 * profile.bin_s:.0f} ms bins), "
              f"held out, {time.perf_counter() - started:.1f} s:")
        for step, rep in (("step 1", result.step1), ("step 2", result.step2)):
            cells = "  ".join(f"{a} r {r:.2f} R2 {r2:+.2f}" for a, r, r2 in zip(AXES, rep.correlation, rep.r_squared))
            print(f"  {step}: {cells}  | mean r {rep.mean_correlation:.2f}")


if __name__ == "__main__":
    main()
