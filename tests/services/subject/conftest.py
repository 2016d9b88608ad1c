"""A decoder calibrated on the subject's day, and an arm that holds still for the subject to see."""

from pathlib import Path

import numpy as np
import pytest

from ait import msgs
from ait.bci.calibration import simulate_calibration
from ait.bci.population import SUBJECT_1
from ait.robot.description import load_description
from ait.runtime import Periodic, Service

CALIBRATION_SEED = 3  # the session both the decoder and the subject are on
NEUTRAL_RAD = load_description().arm.poses_rad["neutral"]


@pytest.fixture(scope="session")
def decoder_path(tmp_path_factory) -> Path:
    """Subject 1's step-2 OLE decoder from the two-step calibration on session CALIBRATION_SEED."""
    path = tmp_path_factory.mktemp("decoders") / "subject_1.npz"
    simulate_calibration(SUBJECT_1, np.random.default_rng(CALIBRATION_SEED)).step2_decoder.save(path)
    return path


class StillArm(Service):
    """WAM_STATE at the neutral pose (moving at ``velocity_rad_s``) and an open hand, for the
    subject to watch without an emulator."""

    name = "still_arm"
    outputs = ("WAM_STATE", "HAND_STATE")
    periodic = (Periodic("publish", hz=100.0),)
    velocity_rad_s = np.zeros(7)

    def publish(self, now, dt):
        arm = msgs.wam_state_t()
        arm.utime, arm.position, arm.velocity = now, NEUTRAL_RAD.tolist(), self.velocity_rad_s.tolist()
        arm.safety = msgs.wam_state_t.SAFETY_ACTIVE
        hand = msgs.hand_state_t()
        hand.utime = now
        self.ctx.publish("WAM_STATE", arm)
        self.ctx.publish("HAND_STATE", hand)
