"""The contract's nominal rates are the rates the rig publishes at: a default rig with vision and
subject 2 (50 Hz bins) in lockstep, every channel counted."""

from collections import Counter

import numpy as np
import pytest

from ait.bci.calibration import simulate_calibration
from ait.bci.population import SUBJECT_2
from ait.contract import CHANNELS
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose

SECONDS = 4.0


@pytest.mark.slow
def test_every_channel_is_published_at_its_nominal_rate(tmp_path):
    decoder = tmp_path / "subject_2.npz"
    simulate_calibration(SUBJECT_2, np.random.default_rng(0)).step2_decoder.save(decoder)
    config = RigConfig.load(None, ["subject.profile=subject_2", f"decoder.decoder_path={decoder}",
                                   "decoder.expected_channels=384", "assist.mode=ait", "trials.mode=ait",
                                   "emulator.start_pose=neutral"])
    counts: Counter = Counter()
    with compose(config) as sim:
        sim.run_for(1.0)  # started, the scene set, the first camera frames through perception
        sim.tap(".*", lambda channel, data, now: counts.update([channel]))
        sim.run_for(SECONDS)
    rates = {name: counts[name] / SECONDS for name, channel in CHANNELS.items() if channel.rate_hz}
    assert rates.pop("HEARTBEAT") >= len(config.names), "one a second from each service, and on a change of state"
    assert rates == pytest.approx({name: CHANNELS[name].rate_hz for name in rates}, rel=0.05)
