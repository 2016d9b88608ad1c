"""What the OLE and Kalman decoders share: bin checks, smoothing, speed gains and the file format.

A decoder is written by calibration and loaded by the decoder service; the file carries its kind,
a format version and the channel count, so that a decoder calibrated for another array
configuration is refused at load time rather than producing nonsense at the bin rate.
"""

import zipfile
from abc import ABC, abstractmethod
from pathlib import Path
from typing import ClassVar, Self

import numpy as np

from ait.bci.encoding import N_AXES, VELOCITY_SCALE
from ait.bci.smoothing import Smoother
from ait.config_error import ConfigError

FORMAT_VERSION = 1
_HEADER = ("kind", "format_version", "n_channels", "bin_s", "window_s", "gains")


class DecoderFileError(ConfigError):
    """A decoder file that cannot be used; the message names the file, the reason and the fix."""

    def __str__(self) -> str:
        return (f"{super().__str__()}; calibrate one with `ait calibrate --out PATH` (`python "
                f"scripts/make_decoder.py PATH` for a simulated subject)")


class BadBin(ValueError):
    """A bin of counts that cannot be decoded; the message says why."""


def check_bin(counts: np.ndarray, n_channels: int) -> np.ndarray:
    """The bin as int64 counts, or BadBin if it has the wrong length or impossible values."""
    counts = np.asarray(counts)
    if counts.shape != (n_channels,):
        raise BadBin(f"bin has shape {counts.shape}, the decoder expects ({n_channels},) counts")
    if not np.all(np.isfinite(counts)) or np.any(counts != np.round(counts)):
        raise BadBin("bin has counts that are not whole numbers")
    negative = np.flatnonzero(counts < 0)
    if negative.size:
        raise BadBin(f"bin has negative counts on {negative.size} channel(s), first {negative[:5].tolist()}")
    return counts.astype(np.int64)


class Decoder(ABC):
    """Streams bins of counts to 4-D commands: vx, vy, vz in m/s and the grasp velocity."""

    kind: ClassVar[str]

    def __init__(self, n_channels: int, bin_s: float, window_s: float, gains=(1.0,) * N_AXES):
        self.n_channels = int(n_channels)
        self.bin_s, self.window_s = float(bin_s), float(window_s)
        self.gains = np.asarray(gains, dtype=float).reshape(N_AXES)
        self._output_scale = VELOCITY_SCALE * self.gains
        self._smoother = Smoother(self.n_channels, self.bin_s, self.window_s)

    def decode(self, counts: np.ndarray) -> np.ndarray:
        """One bin of threshold crossings in; the command for this bin out."""
        rates_hz = self._smoother.push(check_bin(counts, self.n_channels))
        return self._output_scale * self._step(rates_hz)

    def reset(self) -> None:
        """Forget the past bins, e.g. between blocks."""
        self._smoother.reset()
        self._reset_state()

    @abstractmethod
    def _step(self, rates_hz: np.ndarray) -> np.ndarray:
        """Smoothed rates to the normalised velocity u."""

    def _reset_state(self) -> None:  # noqa: B027 - most decoders have no state of their own
        """Decoders with their own state (the Kalman filter) clear it here."""

    @abstractmethod
    def parameters(self) -> dict[str, np.ndarray]:
        """The arrays that, given to the constructor by name, rebuild this decoder."""

    def save(self, path: Path | str) -> None:
        header = dict(kind=self.kind, format_version=FORMAT_VERSION, n_channels=self.n_channels,
                      bin_s=self.bin_s, window_s=self.window_s, gains=self.gains)
        with open(path, "wb") as file:
            np.savez(file, **header, **self.parameters())

    @classmethod
    def load(cls, path: Path | str, n_channels: int) -> Self:
        """The decoder in ``path``, refused unless it is this kind and fits ``n_channels``."""
        try:
            with np.load(path, allow_pickle=False) as file:
                arrays = dict(file)
        except (OSError, ValueError, zipfile.BadZipFile) as error:
            raise DecoderFileError(f"{path}: not a readable decoder file ({error})") from error
        missing = [key for key in _HEADER if key not in arrays]
        if missing:
            raise DecoderFileError(f"{path}: not a decoder file, missing {missing}")
        if arrays["kind"] != cls.kind:
            raise DecoderFileError(f"{path}: is a {arrays['kind']} decoder, expected {cls.kind}")
        if arrays["format_version"] != FORMAT_VERSION:
            raise DecoderFileError(f"{path}: format version {arrays['format_version']}, "
                                   f"this code reads version {FORMAT_VERSION}")
        if arrays["n_channels"] != n_channels:
            raise DecoderFileError(f"{path}: calibrated for {arrays['n_channels']} channels, "
                                   f"but the incoming bins have {n_channels}")
        header = {key: arrays.pop(key) for key in _HEADER}
        try:
            return cls(**arrays, bin_s=header["bin_s"], window_s=header["window_s"], gains=header["gains"])
        except (TypeError, ValueError) as error:
            raise DecoderFileError(f"{path}: inconsistent {cls.kind} parameters ({error})") from error
