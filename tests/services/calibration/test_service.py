"""The calibration experimenter in lockstep: a short observation block on the emulated arm."""

import lcm
import numpy as np
import pytest

from ait import msgs
from ait.bci.population import SUBJECT_1
from ait.calibration.session import run_block
from ait.runtime import ParamError
from services.calibration import Calibration
from services.calibration.service import CalibrationParams


def test_its_declarations_name_contract_channels_and_real_methods():
    Calibration.check_declarations()


@pytest.mark.parametrize("params, message", [
    (dict(mode="guess"), "mode: 'guess' is not one of watch, assist, held_out"),
    (dict(attenuation=1.5), "attenuation: must be within 0..1"),
    (dict(min_radius_m=0.2, max_radius_m=0.1), "min_radius_m: must satisfy 0 < min_radius_m <= max_radius_m"),
    (dict(n_targets=0), "n_targets: must be at least 1"),
])
def test_parameters_it_cannot_use_are_refused(params, message):
    with pytest.raises(ParamError, match=message):
        CalibrationParams(**params)


def test_in_observation_the_arm_reaches_every_target_and_every_bin_is_labelled():
    counts, ideal, block = run_block(SUBJECT_1, 0, 1, {"mode": "watch", "n_targets": 2})
    assert (block.trials, block.arrived, block.timed_out) == (4, 4, 0)
    assert counts.shape == (block.bins, SUBJECT_1.n_channels) and ideal.shape == (block.bins, 4)
    assert block.bins == pytest.approx(block.seconds / SUBJECT_1.bin_s, abs=20), "bins from the first trial on"
    speeds = np.linalg.norm(ideal[:, :3], axis=1)
    assert speeds.max() == pytest.approx(0.15, abs=1e-6) and np.median(speeds) > 0.03
    assert np.ptp(ideal[:, 3]) > 1.0, "the hand opens and closes"


def test_a_reach_block_tells_the_subject_each_target_after_closing_the_hand(tmp_path):
    log_path = tmp_path / "held_out.lcmlog"
    _, ideal, block = run_block(SUBJECT_1, 0, 2, {"mode": "held_out", "n_targets": 1}, record=log_path)
    log = lcm.EventLog(str(log_path), "r")
    tasks = [msgs.task_t.decode(event.data) for event in log if event.channel == "TASK"]
    log.close()
    rest, reach = msgs.task_t.ACTION_REST, msgs.task_t.ACTION_REACH
    assert [t.action for t in tasks] == [rest, reach, reach, rest], "close the hand at rest, out, back, done"
    assert np.linalg.norm(np.subtract(tasks[1].destination, tasks[2].destination)) >= 0.05
    assert ideal[0, 3] == pytest.approx(-1.0), "the reach starts with the hand closed: open it"
    assert block.arrived == 2
