import logging

import numpy as np
import pytest
import yaml

from ait import msgs
from ait.bci.decoder import DecoderFileError
from ait.bci.population import SUBJECT_2
from ait.runtime import Lockstep, ParamError
from ait.validation import validate
from services.decoder import Decoder
from services.decoder.service import DecoderParams, command
from tests.services.decoder.bins import PROFILE, collect, metrics, publish_bins

SETTLE_BINS = 20  # 0.6 s: the 450 ms smoothing window has filled


def test_the_calibration_script_writes_a_decoder_and_its_report(decoder_path):
    report = yaml.safe_load(decoder_path.with_suffix(".report.yaml").read_text())
    assert (report["profile"], report["kind"], report["channels"]) == ("subject_1", "ole", 192)
    assert report["step2"]["correlation"].keys() == {"vx", "vy", "vz", "grasp"}


def test_one_command_per_bin_toward_the_intended_direction(decoder_path):
    intended = np.array([0.06, -0.08, 0.05, 0.0])  # m/s, grasp held
    with Lockstep(seed=1) as sim:
        sim.add(Decoder, DecoderParams(decoder_path=str(decoder_path)))
        bins = collect(sim, "NEURAL_BINS", msgs.neural_bins_t)
        commands = collect(sim, "USER_COMMAND", msgs.user_command_t)
        beats = collect(sim, "HEARTBEAT", msgs.heartbeat_t)
        publish_bins(sim, PROFILE, intended, n_bins=120)
        sim.run_for(1.0)
        beat = beats[-1]
    assert [c.utime for c in commands] == [b.utime for b in bins] and {c.source for c in commands} == {"decoder"}
    mean_velocity = np.mean([c.velocity for c in commands[SETTLE_BINS:]], axis=0)
    cosine = mean_velocity @ intended[:3] / np.linalg.norm(mean_velocity) / np.linalg.norm(intended[:3])
    assert cosine > np.cos(np.radians(20))
    assert beat.state == msgs.heartbeat_t.STATE_RUNNING
    assert (metrics(beat)["bins_decoded"], metrics(beat)["bins_refused"]) == (120, 0)


def test_bins_of_another_array_configuration_are_refused_with_a_degraded_heartbeat(decoder_path, caplog):
    with Lockstep() as sim:
        sim.add(Decoder, DecoderParams(decoder_path=str(decoder_path)))
        commands = collect(sim, "USER_COMMAND", msgs.user_command_t)
        beats = collect(sim, "HEARTBEAT", msgs.heartbeat_t)
        with caplog.at_level(logging.WARNING):
            publish_bins(sim, SUBJECT_2, np.zeros(4), n_bins=40)
            sim.run_for(1.0)
        beat = beats[-1]
    assert commands == []
    assert beat.state == msgs.heartbeat_t.STATE_DEGRADED
    assert "refusing bins: bin has shape (384,), the decoder expects (192,)" in beat.detail
    assert metrics(beat)["bins_refused"] == 40
    assert sum("refusing bins" in r.getMessage() for r in caplog.records) == 1, "logged once"


@pytest.mark.parametrize("params, error, message", [
    (dict(decoder_path=""), ParamError, "decoder.decoder_path: is empty"),
    (dict(decoder_path="missing.npz"), DecoderFileError, "missing.npz: not a readable decoder file"),
    (dict(expected_channels=384), DecoderFileError, "calibrated for 192 channels, but the incoming bins have 384"),
    (dict(kind="kalman"), DecoderFileError, "is a ole decoder, expected kalman"),
], ids=["empty path", "missing file", "channel count", "kind"])
def test_a_decoder_it_cannot_use_is_refused_at_start(decoder_path, params, error, message):
    with Lockstep() as sim:
        sim.add(Decoder, DecoderParams(**{"decoder_path": str(decoder_path), **params}))
        with pytest.raises(error, match=message):
            sim.start()


def test_an_unknown_kind_is_refused():
    with pytest.raises(ParamError, match="kind: 'lda' is not one of ole, kalman"):
        DecoderParams(kind="lda")


def test_an_unreadable_file_is_refused_at_start(tmp_path):
    path = tmp_path / "garbage.npz"
    path.write_bytes(b"not a decoder")
    with Lockstep() as sim:
        sim.add(Decoder, DecoderParams(decoder_path=str(path)))
        with pytest.raises(DecoderFileError, match="garbage.npz: not a readable decoder file"):
            sim.start()


def test_commands_are_clipped_to_the_contract():
    msg = command(1, np.array([30.0, -40.0, 0.0, 7.0]))
    validate(msg)
    assert np.linalg.norm(msg.velocity) == pytest.approx(2.0)
    assert np.allclose(msg.velocity, [1.2, -1.6, 0.0]) and msg.grasp_velocity == 1.0
