"""The chaos command's bad messages: on every channel of the contract, each one is refused by the
decoding and validation the runtime gives every received message (as the chaos command's own
listener checks them)."""

import numpy as np
import pytest

from ait.contract import CHANNELS
from ait.launcher.chaos import checked
from ait.runtime.codecs import codec
from ait.tools.storm import absurd, malformed, storm


def refused(channel: str, payload: bytes) -> bool:
    return checked(channel, payload) is None


@pytest.mark.parametrize("channel", list(CHANNELS))
def test_every_malformed_payload_is_refused(channel):
    rng = np.random.default_rng(7)
    assert all(refused(channel, malformed(CHANNELS[channel].type, rng)) for _ in range(200))


@pytest.mark.parametrize("channel", list(CHANNELS))
def test_the_absurd_message_decodes_and_is_refused_by_validation(channel):
    msg_type = CHANNELS[channel].type
    payload = absurd(msg_type)
    assert codec(msg_type).decode(payload) is not None, "well formed: only its values are absurd"
    assert refused(channel, payload)


def test_a_storm_goes_round_every_channel_and_is_reproducible():
    first = list(storm("malformed", 3 * len(CHANNELS), np.random.default_rng(1)))
    assert [channel for channel, _ in first[:len(CHANNELS)]] == list(CHANNELS)
    assert first == list(storm("malformed", 3 * len(CHANNELS), np.random.default_rng(1)))
    assert all(payload == absurd(CHANNELS[channel].type) for channel, payload in storm("absurd", 40, None))
