"""Causal boxcar smoothing of threshold-crossing counts into rates, as the paper's decoders do."""

import numpy as np


class Smoother:
    """Mean rate over the last ``window_s`` of bins, updated in O(channels) per bin.

    Integer running sums keep it exact however long it runs. Until the window has filled, the mean
    is over the bins seen so far, so the first commands are not biased toward zero.
    """

    def __init__(self, n_channels: int, bin_s: float, window_s: float):
        self.n_bins = max(1, round(window_s / bin_s))
        self.bin_s = bin_s
        self._ring = np.zeros((self.n_bins, n_channels), dtype=np.int64)
        self._sum = np.zeros(n_channels, dtype=np.int64)
        self._pushed = 0

    def push(self, counts: np.ndarray) -> np.ndarray:
        """One bin of counts in; the smoothed rates (Hz) out."""
        slot = self._pushed % self.n_bins
        self._sum += counts - self._ring[slot]
        self._ring[slot] = counts
        self._pushed += 1
        return self._sum / (min(self._pushed, self.n_bins) * self.bin_s)

    def reset(self) -> None:
        self._ring[:] = 0
        self._sum[:] = 0
        self._pushed = 0
