"""One ARAT trial end to end in lockstep: the simulated subject, the decoder, the assist, the servo
and the emulator, with the trials service setting the scene, instructing and scoring."""

import pytest

from ait import msgs
from ait.runtime import Lockstep
from ait.study.protocols import PROTOCOLS, release_area_m
from services.assist import Assist
from services.assist.params import AssistParams
from services.decoder import Decoder
from services.decoder.service import DecoderParams
from services.emulator import Emulator
from services.emulator.service import EmulatorParams
from services.servo import Servo
from services.sim_objects import SimObjects
from services.subject import Subject
from services.subject.service import SubjectParams
from services.trials import Trials
from services.trials.service import TrialsParams
from tests.services.subject.conftest import CALIBRATION_SEED, decoder_path  # noqa: F401 - the fixture

E = msgs.trial_event_t


@pytest.mark.slow
def test_a_simulated_subject_carries_the_cube_onto_the_platform_and_the_trial_is_scored(decoder_path):  # noqa: F811
    lower, upper = release_area_m(PROTOCOLS["arat"], "cube_50mm")
    with Lockstep(seed=2) as sim:
        sim.add(Emulator, EmulatorParams(start_pose="neutral"))
        sim.add(Servo)
        sim.add(Assist, AssistParams(mode="ait", release_area_lower_m=lower, release_area_upper_m=upper))
        sim.add(SimObjects)
        sim.add(Decoder, DecoderParams(decoder_path=str(decoder_path)))
        sim.add(Subject, SubjectParams(session_seed=CALIBRATION_SEED))
        trials = sim.add(Trials, TrialsParams(protocol="arat", object="cube_50mm", trials=1, time_limit_s=40.0))
        events = []
        sim.tap("TRIAL_EVENT", lambda ch, data, now: events.append(msgs.trial_event_t.decode(data)))
        sim.run_for(50.0, stop_when=lambda: trials.done)
    kinds = [e.event for e in events]
    assert trials.done and kinds[0] == E.EVENT_START and kinds[-1] == E.EVENT_SUCCESS
    assert kinds.index(E.EVENT_GRASP) < kinds.index(E.EVENT_LIFT) < kinds.index(E.EVENT_RELEASE)
    summary = trials.records[0].summary
    assert summary.completion_s == pytest.approx(events[-1].elapsed_s) and summary.first_grasp_s < summary.completion_s
