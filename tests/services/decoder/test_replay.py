"""Replaying recorded bins into the decoder gives the recorded commands: in lockstep with
``ait replay``, and across processes with the native lcm-logger and lcm-logplayer over udpm."""

import select
import subprocess
import sys
import time
from pathlib import Path

import lcm
import pytest

from ait import msgs
from ait.rig.config import RigConfig
from ait.runtime import Lockstep
from ait.tools.lcm_install import native_binary
from ait.tools.replay import replay
from services.decoder import Decoder
from services.decoder.service import DecoderParams
from tests.fixtures.bus import Heartbeats, ait_command, private_url, start_service, stop
from tests.services.decoder.bins import BIN_US, PROFILE, neural_bins, publish_bins, session_counts

REPO = Path(__file__).resolve().parents[3]
INTENDED = [0.0, 0.1, 0.0, 0.5]  # m/s, closing


@pytest.fixture
def recorded(decoder_path, tmp_path) -> Path:
    """A lockstep run of the decoder on 60 bins, every message in the log."""
    path = tmp_path / "run.lcmlog"
    with Lockstep(seed=4, record=path) as sim:
        sim.add(Decoder, DecoderParams(decoder_path=str(decoder_path)))
        publish_bins(sim, PROFILE, INTENDED, n_bins=60)
    return path


def test_replaying_the_recorded_bins_gives_the_recorded_commands_bit_for_bit(decoder_path, recorded):
    fed, comparisons = replay(recorded, decoder_rig(decoder_path, seed=5))
    assert fed == 60
    assert [(c.channel, c.recorded, c.replayed, c.identical) for c in comparisons] == [("USER_COMMAND", 60, 60, 60)]


def test_ait_replay_checks_the_log_and_tells_another_decoders_commands_apart(decoder_path, recorded, tmp_path):
    again = tmp_path / "again.lcmlog"
    same = ait_replay(recorded, f"decoder.decoder_path={decoder_path}", "--check", "--record", str(again))
    assert same.returncode == 0, same.stderr
    assert "USER_COMMAND: 60 in the log, 60 replayed, 60 identical" in same.stdout
    assert [e.data for e in lcm.EventLog(str(again), "r") if e.channel == "USER_COMMAND"] == \
        [e.data for e in lcm.EventLog(str(recorded), "r") if e.channel == "USER_COMMAND"]

    other = tmp_path / "other_day.npz"
    subprocess.run([sys.executable, str(REPO / "scripts" / "make_decoder.py"), str(other), "--seed", "4"],
                   check=True, capture_output=True)
    differs = ait_replay(recorded, f"decoder.decoder_path={other}", "--check")
    assert differs.returncode == 1
    assert "USER_COMMAND: 60 in the log, 60 replayed, 0 identical" in differs.stdout


def test_ait_replay_refuses_a_log_without_the_services_inputs(decoder_path, tmp_path):
    empty = tmp_path / "teleop_only.lcmlog"
    with Lockstep(record=empty) as sim:
        sim.run_for(0.1)
    result = ait_replay(empty, f"decoder.decoder_path={decoder_path}")
    assert result.returncode == 2 and "no events on NEURAL_BINS: nothing to feed" in result.stderr


def decoder_rig(decoder_path: Path, seed: int = 0) -> RigConfig:
    return RigConfig(services=("decoder",), objects_from="none", seed=seed,
                     params={"decoder": DecoderParams(decoder_path=str(decoder_path))})


def ait_replay(log: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([*ait_command(), "replay", str(log), "decoder", "--set", *args],
                          capture_output=True, text=True, timeout=60)


class Listener:
    """Every payload heard on one channel of a udpm bus, with its arrival time."""

    def __init__(self, url: str, channel: str):
        self.received: list[bytes] = []
        self._lc = lcm.LCM(url)
        self._lc.subscribe(channel, lambda channel, data: self.received.append(data)).set_queue_capacity(1000)

    def listen(self, seconds: float, until_count: int | None = None) -> None:
        deadline = time.monotonic() + seconds
        while (remaining := deadline - time.monotonic()) > 0 and len(self.received) != until_count:
            if select.select([self._lc.fileno()], [], [], min(remaining, 0.01))[0]:
                self._lc.handle()


def started_decoder(url: str, decoder_path: Path, *args: str) -> subprocess.Popen:
    process = start_service("decoder", url, "--set", f"decoder_path={decoder_path}", *args)
    running = Heartbeats(url).wait_for(lambda beats: "decoder" in beats, timeout_s=20)
    if not running:
        stop(process)
        pytest.fail(f"the decoder did not start: {process.stdout.read()}")
    return process


def wait_until_logging(logs: Path, timeout_s: float = 10.0) -> None:
    """Until the logger has written something it heard (the decoder's heartbeat) to its log."""
    deadline = time.monotonic() + timeout_s
    while not any(path.stat().st_size for path in logs.glob("*.lcmlog")):
        assert time.monotonic() < deadline, f"lcm-logger wrote nothing to {logs} in {timeout_s} s"
        time.sleep(0.05)


N_BINS = 100  # 3 s at 33 Hz


def same_start(data: bytes) -> bytes:
    """A command as the decoder's first start would have sent it: another start has another id."""
    command = msgs.user_command_t.decode(data)
    command.publisher_id = 0
    return command.encode()


@pytest.mark.slow
@pytest.mark.network
def test_bins_logged_by_lcm_logger_and_played_by_lcm_logplayer_give_the_live_commands(decoder_path, tmp_path):
    live_url, replay_url = private_url(), private_url()
    logs = tmp_path / "logs"
    logger = subprocess.Popen([*ait_command(), "record", "--dir", str(logs), "--url", live_url, "--",
                               "--flush-interval=10", "--quiet"])
    decoder = started_decoder(live_url, decoder_path)
    live = Listener(live_url, "USER_COMMAND")
    try:
        wait_until_logging(logs)
        publisher = lcm.LCM(live_url)
        start = time.monotonic()
        for index, counts in enumerate(session_counts(PROFILE, INTENDED, N_BINS, seed=2)):
            live.listen(start + (index + 1) * BIN_US / 1e6 - time.monotonic())
            publisher.publish("NEURAL_BINS", neural_bins(index, time.time_ns() // 1000, counts).encode())
        live.listen(2.0, until_count=N_BINS)
    finally:
        assert stop(decoder) == 0
        assert stop(logger) == 0, "lcm-logger did not close its log on SIGTERM"
    assert len(live.received) == N_BINS, "a command per bin, live"
    (log,) = logs.glob("*.lcmlog")
    assert [e.data for e in lcm.EventLog(str(log), "r") if e.channel == "USER_COMMAND"] == live.received

    decoder = started_decoder(replay_url, decoder_path, "--replay")  # the log's bins carry the log's stamps
    replayed = Listener(replay_url, "USER_COMMAND")
    try:
        player = subprocess.Popen([str(native_binary("lcm-logplayer")), f"--lcm-url={replay_url}",
                                   "--regexp=NEURAL_BINS", str(log)])
        replayed.listen(20.0, until_count=N_BINS)
        assert player.wait(10) == 0
    finally:
        stop(decoder)
    assert [same_start(data) for data in replayed.received] == [same_start(data) for data in live.received], \
        "the commands of the played log are the live ones, bit for bit but for the decoder's start"
    assert len({msgs.user_command_t.decode(data).publisher_id for data in live.received + replayed.received}) == 2

    fed, comparisons = replay(log, decoder_rig(decoder_path))
    assert (fed, comparisons[0].identical) == (N_BINS, N_BINS), "and so are those of ait replay in lockstep"
