"""Subject -> decoder -> assist (direct control) -> servo -> emulator, in lockstep: the BCI loop."""

import numpy as np
import pytest

from ait import msgs
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose
from services.assist import Assist
from services.assist.params import AssistParams
from services.decoder import Decoder
from services.decoder.service import DecoderParams
from services.emulator.service import EmulatorParams
from services.servo.params import ServoParams
from services.subject import Subject
from services.subject.service import SubjectParams
from tests.services.servo.conftest import ServoRig
from tests.services.subject.conftest import CALIBRATION_SEED

DESCRIPTION = load_description()
SAMPLE_S = 0.1


@pytest.fixture
def bci_rig(decoder_path):
    rig = ServoRig(ServoParams(), EmulatorParams(start_pose="neutral"),
                   [(Assist, AssistParams()), (Decoder, DecoderParams(decoder_path=str(decoder_path))),
                    (Subject, SubjectParams(session_seed=CALIBRATION_SEED))])
    rig.sim.run_for(0.3)  # the first views of the arm
    yield rig
    rig.sim.close()


def hand_m(rig: ServoRig) -> np.ndarray:
    return grasp_pose(DESCRIPTION, np.array(rig.last().position))[:3, 3]


def test_a_reach_under_direct_control_gets_near_the_target_noisily(bci_rig):
    start_m = hand_m(bci_rig)
    target_m = start_m + np.array([0.1, -0.15, -0.1])  # 21 cm forward, right and down
    reach = msgs.task_t()
    reach.action, reach.destination = msgs.task_t.ACTION_REACH, target_m.tolist()
    bci_rig.sim.publish("TASK", reach)
    path = []
    for _ in range(round(10.0 / SAMPLE_S)):
        bci_rig.sim.run_for(SAMPLE_S)
        path.append(hand_m(bci_rig))
    path = np.array(path)
    distance_m = np.linalg.norm(path - target_m, axis=1)
    settled = distance_m[len(path) // 2:]  # the last 5 s
    assert np.median(settled) < 0.05 and settled.max() < 0.1, "near the target and staying there"
    assert np.all(distance_m[:10] > 0.1), "the first second: the decoder's smoothing and the delay"
    path_ratio = np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)) / np.linalg.norm(target_m - start_m)
    assert path_ratio > 1.5, "noisily: hovering round the target, not a straight line"
    assert np.std(path[len(path) // 2:], axis=0).max() > 0.005, "it does not stabilise"
    assert bci_rig.last().safety == msgs.wam_state_t.SAFETY_ACTIVE
