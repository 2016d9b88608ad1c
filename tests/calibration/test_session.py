"""The two-step calibration on the rig in lockstep, through ``ait calibrate``: the decoder it writes,
its report, its reproducibility, and (slow) how well each profile's decoders do on held-out data."""

import numpy as np
import pytest
import yaml

from ait import msgs
from ait.bci.ole import OleDecoder
from ait.bci.population import SUBJECT_1, SUBJECT_2
from ait.calibration.cli import report_path, step1_path
from ait.calibration.session import Session, calibrate_on_rig
from ait.cli import main
from ait.runtime import Lockstep
from services.decoder import Decoder
from services.decoder.service import DecoderParams
from services.subject import Subject
from services.subject.service import SubjectParams
from tests.services.subject.conftest import StillArm

# the shortest session that stays well posed: with 3 observation targets, some sessions' step-1 decoder
# read the grasp too weakly to open the hand in step 2, whose grasp label was then constant (refused: no
# channel tuned to the grasp). With 4, seeds 4 and (since the servo feeds the reference's acceleration
# forward, which changes every arm path) 5 still are; 1-3 and 6 are not
SHORT = ["--step1-targets", "4", "--step2-targets", "1", "--held-out-targets", "1"]


def calibrate(out, seed: int = 6) -> None:
    assert main(["calibrate", "--profile", "subject_1", "--out", str(out), "--seed", str(seed), *SHORT]) == 0


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("calibration") / "subject_1.npz"
    calibrate(out)
    return out


def test_it_writes_a_decoder_that_the_decoder_service_runs_on_the_subjects_bins(short_run):
    assert step1_path(short_run).exists()
    with Lockstep(seed=1) as sim:
        sim.add(StillArm)
        sim.add(Subject, SubjectParams(session_seed=4))
        decoder = sim.add(Decoder, DecoderParams(decoder_path=str(short_run), expected_channels=192))
        commands = []
        sim.tap("USER_COMMAND", lambda _channel, data, now: commands.append(msgs.user_command_t.decode(data)))
        sim.run_for(1.0)  # a bin at the start and one every 30 ms
    assert len(commands) == 34 and decoder.ctx.metrics["bins_refused"] == 0
    assert all(np.all(np.isfinite(c.velocity)) for c in commands)


def test_the_report_shows_both_steps_and_every_block(short_run):
    report = yaml.safe_load(report_path(short_run).read_text())
    assert (report["profile"], report["seed"], report["kind"], report["channels"]) == ("subject_1", 6, "ole", 192)
    for step in ("step1", "step2"):
        assert set(report[step]) == {"correlation", "r_squared"}
        assert all(np.isfinite(v) for v in report[step]["correlation"].values())
    blocks = [(b["mode"], b["attenuation"]) for b in report["blocks"]]
    assert blocks == [("watch", 0.0), ("assist", 0.7), ("assist", 0.5), ("assist", 0.3), ("held_out", 0.0)]
    assert all(b["bins"] > 0 for b in report["blocks"])


def arrays(path) -> dict[str, np.ndarray]:
    with np.load(path) as file:
        return dict(file)


def test_the_same_seed_writes_the_same_decoder_bit_for_bit(short_run, tmp_path):
    """Array by array: the .npz's zip entries carry the time of writing."""
    again = tmp_path / "again.npz"
    calibrate(again)
    first, second = arrays(short_run), arrays(again)
    assert first.keys() == second.keys()
    assert all(first[key].tobytes() == second[key].tobytes() for key in first)
    assert report_path(short_run).read_text() == report_path(again).read_text()


@pytest.mark.slow
@pytest.mark.parametrize("profile", [SUBJECT_1, pytest.param(SUBJECT_2, marks=pytest.mark.long)], ids=lambda p: p.name)
def test_a_full_calibration_decodes_held_out_reaches(profile, tmp_path):
    """r of 0.3-0.85 per translation axis: the cursor model's step 2 gives 0.44-0.68 on these
    implants (simulate_calibration, seed 0); below 0.3 a subject could not reach the targets, above
    0.85 the simulated subject would be cleaner than its noise model allows. Seed 0: subject_1
    0.53/0.65/0.61 (step 1 0.29/0.39/0.50), subject_2 0.57/0.65/0.68 (step 1 0.48/0.65/0.67); about 2
    minutes each."""
    result = calibrate_on_rig(profile, 0, tmp_path / "step1.npz", Session())
    OleDecoder.load(tmp_path / "step1.npz", profile.n_channels)
    step1, step2 = result.step1, result.step2
    assert np.all((0.3 < step2.correlation[:3]) & (step2.correlation[:3] < 0.85)), step2
    assert step2.mean_correlation > step1.mean_correlation, (step1, step2)
    assert np.mean(step2.r_squared[:3]) > np.mean(step1.r_squared[:3]), "step 2's gains fit a reaching subject"
    assisted = [block for block in result.blocks if block.mode == "assist"]
    assert sum(b.arrived for b in assisted) >= 0.6 * sum(b.trials for b in assisted)
