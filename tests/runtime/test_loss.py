"""Injected message loss: checked configs, each receiver's own losses, reproducible in lockstep,
counted in the heartbeat, and the same option in a real-time process."""

import math

import pytest
import yaml

from ait import msgs
from ait.rig.config import RigConfig
from ait.runtime import Lockstep
from ait.runtime.loss import check_loss
from ait.runtime.params import ParamError
from tests.fixtures.bus import Heartbeats, metric, private_url, start_service, stop
from tests.fixtures.services import Listener, NoisyFilter, NoisySource

SENT = 50 * 20  # NoisySource's commands in 20 s


def test_a_loss_config_names_contract_channels_and_fractions_below_one():
    assert check_loss({"USER_COMMAND": 0.2, "WAM_STATE": 0, "OBJECTS": 0.5}) == {"USER_COMMAND": 0.2, "OBJECTS": 0.5}
    for bad, reason in (({"USER_COMAND": 0.2}, "not a channel of the contract"),
                        ({"WAM_STATE": 1.0}, "from 0 up to 1"), ({"WAM_STATE": -0.1}, "from 0 up to 1"),
                        ({"WAM_STATE": math.nan}, "from 0 up to 1"), ({"WAM_STATE": True}, "from 0 up to 1"),
                        ({"WAM_STATE": "lots"}, "from 0 up to 1"), ([0.2], "mapping of channel")):
        with pytest.raises(ParamError, match=reason):
            check_loss(bad)


def test_overrides_add_channels_to_a_configs_loss_and_zero_ends_one():
    config = RigConfig(inject_loss={"WAM_STATE": 0.1}).with_overrides(["inject_loss.USER_COMMAND=0.2"])
    assert config.inject_loss == {"WAM_STATE": 0.1, "USER_COMMAND": 0.2}
    assert config.with_overrides(["inject_loss.WAM_STATE=0"]).inject_loss == {"USER_COMMAND": 0.2}
    assert yaml.safe_load(config.to_yaml())["inject_loss"] == {"WAM_STATE": 0.1, "USER_COMMAND": 0.2}
    assert RigConfig().as_mapping()["inject_loss"] == {}  # off by default, and written so


def run(loss, seed=4):
    """20 s of a noisy source, a filter and a listener: heartbeats, commands the listener heard, the
    state of the filter's own random stream, and the filter's output."""
    with Lockstep(seed=seed, loss=loss) as sim:
        beats, targets = {}, []
        sim.tap("HEARTBEAT", lambda channel, data, now: beats.__setitem__(*_named(data)))
        sim.tap("SERVO_TARGET", lambda channel, data, now: targets.append(data))
        sim.add(NoisySource)
        noisy_filter, listener = sim.add(NoisyFilter), sim.add(Listener)
        sim.run_for(20.0)
    return beats, listener.ctx.metrics["commands"], noisy_filter.ctx.rng.bit_generator.state, targets


def _named(data: bytes) -> tuple[str, msgs.heartbeat_t]:
    beat = msgs.heartbeat_t.decode(data)
    return beat.name, beat


def test_each_receiver_loses_its_own_share_and_the_heartbeat_counts_it():
    beats, heard, _, _ = run({"USER_COMMAND": 0.2})
    dropped = metric(beats["listener"], "injected_drops")
    assert heard + dropped == SENT
    # binomial(1000, 0.2): sd 12.6; 4 sd either side
    assert 150 < dropped < 250 and 150 < metric(beats["noisy_filter"], "injected_drops") < 250
    # a loss is the transport's: not received, not a reject (the listener also hears SERVO_TARGET, unlost)
    assert beats["listener"].messages_received == heard + metric(beats["listener"], "targets")
    assert beats["listener"].num_rejects == 0
    assert "injected_drops" not in beats["noisy_source"].metric_names  # it receives nothing lossy


def test_loss_in_lockstep_is_the_same_for_a_seed_and_leaves_the_services_own_streams_alone():
    first, again, other = run({"USER_COMMAND": 0.2}), run({"USER_COMMAND": 0.2}), run({"USER_COMMAND": 0.2}, seed=5)
    assert first[3] == again[3] and first[1] == again[1]
    assert first[1] != other[1]
    lossless = run({})
    assert lossless[1] == SENT and "injected_drops" not in lossless[0]["listener"].metric_names
    assert first[2] == lossless[2], "the filter drew as many numbers of its own as without loss"
    assert len(first[3]) == len(lossless[3]) and first[3] != lossless[3]  # what the lost commands changed


@pytest.mark.network
def test_a_real_time_service_loses_what_its_rig_config_injects(tmp_path):
    config = tmp_path / "rig.yaml"
    config.write_text(yaml.safe_dump({"seed": 1, "inject_loss": {"USER_COMMAND": 0.5}}))
    url = private_url()
    heartbeats = Heartbeats(url)
    source = start_service("tests.fixtures.services:NoisySource", url)
    listener = start_service("tests.fixtures.services:Listener", url, "--config", str(config))
    try:
        assert heartbeats.wait_for(lambda hb: metric(hb.get("listener"), "commands") >= 100, timeout_s=20), \
            "the listener heard too little"
        beat = heartbeats.latest["listener"]
        heard, dropped = metric(beat, "commands"), metric(beat, "injected_drops")
    finally:
        codes = [stop(p) for p in (source, listener)]
    assert codes == [0, 0]
    assert 0.35 < dropped / (heard + dropped) < 0.65
