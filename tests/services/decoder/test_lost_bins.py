"""Lost bins (gaps in bin_index) are counted and logged once; decoding goes on."""

import logging

import numpy as np

from ait import msgs
from ait.runtime import Lockstep
from services.decoder import Decoder
from services.decoder.service import DecoderParams
from tests.services.decoder.bins import BIN_US, PROFILE, collect, metrics, neural_bins, session_counts

# bins 0-9, 13-19 (3 lost), 25-29 (5 lost), then the source restarts at 0-4 (none lost)
INDICES = [*range(10), *range(13, 20), *range(25, 30), *range(5)]


def test_gaps_are_counted_logged_once_and_every_bin_that_came_is_decoded(decoder_path, caplog):
    with Lockstep() as sim:
        sim.add(Decoder, DecoderParams(decoder_path=str(decoder_path)))
        commands = collect(sim, "USER_COMMAND", msgs.user_command_t)
        beats = collect(sim, "HEARTBEAT", msgs.heartbeat_t)
        sim.start()
        with caplog.at_level(logging.WARNING):
            for index, counts in zip(INDICES, session_counts(PROFILE, np.zeros(4), len(INDICES))):
                sim.run_until(sim.now + BIN_US)
                sim.publish("NEURAL_BINS", neural_bins(index, sim.now, counts))
            sim.run_for(1.0)
    beat = beats[-1]  # the last, on stop
    assert len(commands) == len(INDICES)
    assert (metrics(beat)["bins_lost"], metrics(beat)["bins_decoded"]) == (8, len(INDICES))
    assert beats[-2].state == msgs.heartbeat_t.STATE_RUNNING, "a loss is not a fault of the decoder"
    warnings = [r.getMessage() for r in caplog.records if "lost" in r.getMessage()]
    assert warnings == ["decoder: 3 bins lost before bin 13; further losses are counted in the "
                        "heartbeat's bins_lost, not logged"]
