"""The linear encoding model f = b0 + B u shared by the population, the OLE and the Kalman filter.

u is the normalised 4-D velocity: the three translation axes divided by a reference speed and the
grasp velocity as is, so that all four axes have comparable ranges (about -1..1) and one ridge
penalty suits them all.
"""

from dataclasses import dataclass

import numpy as np

N_AXES = 4  # vx, vy, vz (m/s) and grasp (-1..1)
REFERENCE_SPEED_M_S = 0.15  # a brisk reach of the WAM under BCI control; maps to |u| = 1
VELOCITY_SCALE = np.array([REFERENCE_SPEED_M_S] * 3 + [1.0])


def normalise_velocity(velocity: np.ndarray) -> np.ndarray:
    """(..., 4) velocity in m/s and grasp units to the unitless u of the tuning model."""
    return np.asarray(velocity, dtype=float) / VELOCITY_SCALE


@dataclass(frozen=True, eq=False)
class Encoding:
    """A fitted encoding model; per channel i: f_i = baselines_hz[i] + modulation_hz[i] . u."""

    baselines_hz: np.ndarray  # (N,)
    modulation_hz: np.ndarray  # (N, 4): depth m_i = |row|, preferred direction = row / m_i
    residual_var_hz2: np.ndarray  # (N,) variance of what the velocity does not explain

    def predict_hz(self, velocity: np.ndarray) -> np.ndarray:
        """(T, 4) physical velocities to the (T, N) rates the model expects."""
        return self.baselines_hz + normalise_velocity(velocity) @ self.modulation_hz.T

    def usable(self, min_rate_hz: float = 0.5, excluded: np.ndarray | None = None) -> np.ndarray:
        """Channels worth decoding: firing, tuned and not excluded by the experimenter.

        Dead channels have no variance, so they would get infinite weight in S^-1 if kept.
        """
        depth_hz = np.linalg.norm(self.modulation_hz, axis=1)
        keep = (self.baselines_hz >= min_rate_hz) & (depth_hz > 0) & (self.residual_var_hz2 > 0)
        return keep if excluded is None else keep & ~np.asarray(excluded, dtype=bool)


def fit_encoding(rates_hz: np.ndarray, velocity: np.ndarray, ridge: float = 1.0) -> Encoding:
    """Ridge regression with an unpenalised intercept of (T, N) rates on (T, 4) velocities.

    The ridge keeps the fit sane on short calibration blocks where some axes barely move (grasp);
    it is in units of summed squared normalised velocity, so 1 is small next to a block of bins.
    """
    rates_hz = np.asarray(rates_hz, dtype=float)
    u = normalise_velocity(velocity)
    u_mean, f_mean = u.mean(axis=0), rates_hz.mean(axis=0)
    u_c, f_c = u - u_mean, rates_hz - f_mean
    modulation_hz = np.linalg.solve(u_c.T @ u_c + ridge * np.eye(N_AXES), u_c.T @ f_c).T
    baselines_hz = f_mean - modulation_hz @ u_mean
    residual_hz = f_c - u_c @ modulation_hz.T
    return Encoding(baselines_hz, modulation_hz, np.mean(residual_hz**2, axis=0))
