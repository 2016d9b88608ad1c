"""The indirect optimal linear estimator (OLE) of Collinger et al. 2013, the paper's decoder.

With normalised rates z = (f - b0) / m and preferred directions P = B / m, the estimate is
u = (P^T S^-1 P)^-1 P^T S^-1 z. Weighting by S, the residual variance in the normalised space,
lets the well-tuned quiet channels count more than the noisy ones, and the inverse of P^T S^-1 P
removes the bias a plain population vector has when preferred directions are not uniform. All of
it folds into one (4, N) matrix and an offset, so decoding a bin is one matrix-vector product.
"""

import numpy as np

from ait.bci.decoder import Decoder
from ait.bci.encoding import N_AXES, Encoding


class OleDecoder(Decoder):
    kind = "ole"

    def __init__(self, baselines_hz, modulation_hz, normalised_noise_var, used, *,
                 bin_s, window_s, gains=(1.0,) * N_AXES):
        self.baselines_hz = np.asarray(baselines_hz, dtype=float)
        self.modulation_hz = np.asarray(modulation_hz, dtype=float)
        self.normalised_noise_var = np.asarray(normalised_noise_var, dtype=float)
        self.used = np.asarray(used, dtype=bool)
        n_channels = self.baselines_hz.shape[0]
        if self.modulation_hz.shape != (n_channels, N_AXES) or self.used.shape != (n_channels,) \
                or self.normalised_noise_var.shape != (n_channels,):
            raise ValueError(f"parameter shapes disagree for {n_channels} channels")
        super().__init__(n_channels, bin_s, window_s, gains)
        depth_hz = np.linalg.norm(self.modulation_hz, axis=1)
        preferred = np.divide(self.modulation_hz, depth_hz[:, None], out=np.zeros_like(self.modulation_hz),
                              where=self.used[:, None])
        weight = np.divide(1.0, self.normalised_noise_var, out=np.zeros(n_channels), where=self.used)
        # (P^T S^-1 P)^-1 P^T S^-1 diag(1/m): from raw rates, after subtracting the baselines
        weighted = preferred.T * np.divide(weight, depth_hz, out=np.zeros(n_channels), where=self.used)
        information = preferred.T @ (weight[:, None] * preferred)
        if (rank := np.linalg.matrix_rank(information)) < N_AXES:
            raise ValueError(f"the decoder's channels are tuned to {rank} independent directions of the "
                             f"{N_AXES} axes (vx, vy, vz, grasp): its calibration data did not move every "
                             f"axis; record more targets")
        self.matrix = np.linalg.solve(information, weighted)
        self.offset = self.matrix @ self.baselines_hz

    @classmethod
    def from_encoding(cls, encoding: Encoding, *, bin_s: float, window_s: float, weighted: bool = True,
                      used: np.ndarray | None = None, gains=(1.0,) * N_AXES) -> "OleDecoder":
        """The decoder for a fitted encoding; S = residual variance / m^2, or I if not weighted."""
        used = encoding.usable() if used is None else used
        depth2_hz2 = np.sum(encoding.modulation_hz**2, axis=1)
        noise_var = (np.divide(encoding.residual_var_hz2, depth2_hz2, out=np.ones_like(depth2_hz2), where=used)
                     if weighted else np.ones_like(depth2_hz2))
        return cls(encoding.baselines_hz, encoding.modulation_hz, noise_var, used,
                   bin_s=bin_s, window_s=window_s, gains=gains)

    def decode_rates(self, rates_hz: np.ndarray) -> np.ndarray:
        """(..., N) smoothed rates to commands, without the bin checks and smoothing of decode."""
        return self._output_scale * (np.asarray(rates_hz) @ self.matrix.T - self.offset)

    def _step(self, rates_hz: np.ndarray) -> np.ndarray:
        return self.matrix @ rates_hz - self.offset

    def parameters(self) -> dict[str, np.ndarray]:
        return dict(baselines_hz=self.baselines_hz, modulation_hz=self.modulation_hz,
                    normalised_noise_var=self.normalised_noise_var, used=self.used)
