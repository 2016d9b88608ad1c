"""Injected message loss: a fault to test a rig under, off unless its rig config asks for it.

A rig config's ``inject_loss`` maps channels to fractions (``{USER_COMMAND: 0.2, WAM_STATE: 0.2}``).
Each service that receives such a channel loses each of its messages with that probability, on
its own (as UDP multicast loses a datagram at one receiver and not at another), before decoding:
the loss is the transport's, so it is not a reject; the heartbeat reports it as
``injected_drops``. The draws come from a stream of their own per service, derived from the rig's
seed apart from the service's stream: a lockstep rig with loss is reproducible, and its services
draw the same numbers they would without it.
"""

import zlib
from collections.abc import Callable, Mapping

import numpy as np

from ait.contract import CHANNELS
from ait.runtime.params import ParamError

LOSS_KEY = "inject_loss"
_STREAM = 0x1055  # the loss stream's place in a service's spawn key, beside its own


def check_loss(value, source: str = "") -> dict[str, float]:
    """A rig config's ``inject_loss``, checked: contract channels, fractions from 0 up to (not
    including) 1; channels at 0 left out."""
    if not isinstance(value, Mapping):
        raise ParamError(f"expected a mapping of channel to fraction lost, got {value!r}", LOSS_KEY, source)
    fractions = {}
    for channel, fraction in value.items():
        key = f"{LOSS_KEY}.{channel}"
        if channel not in CHANNELS:
            raise ParamError(f"{channel!r} is not a channel of the contract (ait/contract.py)", key, source)
        if isinstance(fraction, bool) or not isinstance(fraction, (int, float)) or not 0 <= fraction < 1:
            raise ParamError(f"expected a fraction from 0 up to 1 (not 1: nothing would arrive), got {fraction!r}",
                             key, source)
        if fraction > 0:
            fractions[channel] = float(fraction)
    return fractions


def loss_rng(seed: int | None, service_name: str) -> np.random.Generator:
    """The draws of one service's injected loss: fresh entropy without a seed."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(zlib.crc32(service_name.encode()), _STREAM)))


class Loss:
    """One service's injected loss: wraps the deliverer of each lossy channel, counting what it drops."""

    def __init__(self, fractions: Mapping[str, float], rng: np.random.Generator):
        self.fractions = dict(fractions)
        self.dropped = 0
        self._random = rng.random

    def __bool__(self) -> bool:
        return bool(self.fractions)

    def wrap(self, channel: str, deliver: Callable[[bytes, int], None]) -> Callable[[bytes, int], None]:
        fraction = self.fractions.get(channel, 0.0)
        if not fraction:
            return deliver

        def lossy(data: bytes, now: int) -> None:
            if self._random() < fraction:
                self.dropped += 1
                return
            deliver(data, now)

        return lossy

