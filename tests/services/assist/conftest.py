import pytest

from services.assist import Assist
from services.assist.params import AssistParams
from services.emulator.service import EmulatorParams
from services.servo.params import ServoParams
from tests.services.servo.conftest import ServoRig


@pytest.fixture
def assist_rig():
    """assist_rig(AssistParams(...)): the emulator, the servo and assist in lockstep, closed after the test."""
    rigs = []

    def build(assist: AssistParams = AssistParams()) -> ServoRig:
        rigs.append(ServoRig(ServoParams(), EmulatorParams(start_pose="neutral"), [(Assist, assist)]))
        return rigs[-1]

    yield build
    for rig in rigs:
        rig.sim.close()
