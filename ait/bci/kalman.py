"""A Kalman-filter decoder (Wu et al. 2006), the usual alternative to the OLE.

State x = the normalised 4-D velocity u; x_t = A x_{t-1} + w (cov W), y_t - b0 = H x_t + q (cov Q),
with y the smoothed rates of the usable channels. The prior on smooth movement (A, W) is what the
OLE lacks. filterpy names the noises the other way round from Wu: its ``Q`` is the process noise
(our W) and its ``R`` the measurement noise (our Q). The full filter inverts an N x N matrix every
bin; the gain converges within a second, so the steady-state option precomputes it from the
discrete algebraic Riccati equation and each bin costs two matrix-vector products.
"""

import numpy as np
from filterpy.kalman import KalmanFilter
from scipy.linalg import solve_discrete_are

from ait.bci.decoder import Decoder
from ait.bci.encoding import N_AXES, fit_encoding, normalise_velocity


class KalmanDecoder(Decoder):
    kind = "kalman"

    def __init__(self, transition, process_noise, observation_hz, measurement_noise_hz2, baselines_hz,
                 used, steady_state=True, *, bin_s, window_s, gains=(1.0,) * N_AXES):
        self.transition = np.asarray(transition, dtype=float)  # A
        self.process_noise = np.asarray(process_noise, dtype=float)  # W
        self.observation_hz = np.asarray(observation_hz, dtype=float)  # H, usable channels only
        self.measurement_noise_hz2 = np.asarray(measurement_noise_hz2, dtype=float)  # Q
        self.baselines_hz = np.asarray(baselines_hz, dtype=float)  # usable channels only
        self.used = np.asarray(used, dtype=bool)
        self.steady_state = bool(steady_state)
        n_used = int(self.used.sum())
        if self.observation_hz.shape != (n_used, N_AXES) or self.baselines_hz.shape != (n_used,) \
                or self.measurement_noise_hz2.shape != (n_used, n_used):
            raise ValueError(f"parameter shapes disagree for {n_used} usable channels")
        super().__init__(self.used.size, bin_s, window_s, gains)
        self._filter = KalmanFilter(dim_x=N_AXES, dim_z=n_used)
        self._filter.F, self._filter.H = self.transition, self.observation_hz
        self._filter.Q, self._filter.R = self.process_noise, self.measurement_noise_hz2
        if self.steady_state:
            prior = solve_discrete_are(self.transition.T, self.observation_hz.T,
                                       self.process_noise, self.measurement_noise_hz2)
            innovation = self.observation_hz @ prior @ self.observation_hz.T + self.measurement_noise_hz2
            gain = np.linalg.solve(innovation, self.observation_hz @ prior).T  # P H^T S^-1
            self._state_matrix = (np.eye(N_AXES) - gain @ self.observation_hz) @ self.transition
            self._gain, self._gain_offset = gain, gain @ self.baselines_hz
        self._reset_state()

    def _reset_state(self) -> None:
        self._state = np.zeros(N_AXES)
        self._filter.x = np.zeros((N_AXES, 1))
        self._filter.P = self.process_noise.copy()

    def _step(self, rates_hz: np.ndarray) -> np.ndarray:
        y_hz = rates_hz[self.used]
        if self.steady_state:
            self._state = self._state_matrix @ self._state + self._gain @ y_hz - self._gain_offset
            return self._state
        self._filter.predict()
        self._filter.update(y_hz - self.baselines_hz)
        return self._filter.x[:, 0]

    def parameters(self) -> dict[str, np.ndarray]:
        return dict(transition=self.transition, process_noise=self.process_noise,
                    observation_hz=self.observation_hz, measurement_noise_hz2=self.measurement_noise_hz2,
                    baselines_hz=self.baselines_hz, used=self.used, steady_state=np.array(self.steady_state))


def fit_kalman(rates_hz: np.ndarray, velocity: np.ndarray, *, bin_s: float, window_s: float,
               ridge: float = 1.0, steady_state: bool = True, gains=(1.0,) * N_AXES) -> KalmanDecoder:
    """Least-squares A, W, H, Q (Wu et al. 2006) from (T, N) rates and the (T, 4) velocities."""
    u = normalise_velocity(velocity)
    before, after = u[:-1], u[1:]
    transition = np.linalg.lstsq(before, after, rcond=None)[0].T
    step_error = after - before @ transition.T
    encoding = fit_encoding(rates_hz, velocity, ridge)
    used = encoding.usable()
    residual_hz = (np.asarray(rates_hz) - encoding.predict_hz(velocity))[:, used]
    return KalmanDecoder(transition, step_error.T @ step_error / len(step_error),
                         encoding.modulation_hz[used], residual_hz.T @ residual_hz / len(residual_hz),
                         encoding.baselines_hz[used], used, steady_state,
                         bin_s=bin_s, window_s=window_s, gains=gains)
