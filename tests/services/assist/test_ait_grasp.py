"""The paper's contrast, in lockstep with the emulator and the servo: a user whose commands only
point roughly at a 5 cm cube (a misjudged depth, slow wandering errors) gets it grasped and lifted
under AIT; the same user in direct control does not."""

import numpy as np
import pytest

from ait import msgs
from ait.bci.intention import IntentionNoise
from services.assist import Assist
from services.assist.params import AssistParams
from services.emulator.service import EmulatorParams
from services.servo.params import ServoParams
from services.sim_objects import SimObjects
from services.sim_objects.service import SimObjectsParams
from tests.services.servo.conftest import ServoRig, grasp

COMMAND_PERIOD_S = 0.03  # subject 1's bins
CUBE = np.array([0.5, 0.1, 0.025])
# where the user takes the cube's top to be: 5.7 cm off (depth is hard to judge from the chair)
AIM = CUBE + [0.0, 0.0, 0.03] + [0.045, -0.035, 0.0]
SPEED_M_S = 0.1
THERE_M = 0.04  # this close, the user takes the hand to be at the cube and stops steering
NOISE_STD = 0.15  # normalised (x 0.15 m/s): wandering errors as in decoded commands


class User:
    """Heads for a point with a proportional law until it seems reached, then only lets the command
    drift (slow noise on top throughout)."""

    def __init__(self, rig: ServoRig, seed: int):
        self.rig = rig
        self.noise = IntentionNoise(NOISE_STD, 0.5, COMMAND_PERIOD_S, np.random.default_rng(seed))

    def drive(self, aim: np.ndarray | None, grasp_velocity: float, seconds: float) -> None:
        """Toward ``aim``, or up (None), for ``seconds``."""
        arrived = False
        for _ in range(round(seconds / COMMAND_PERIOD_S)):
            hand = grasp(self.rig.last())[:3, 3]
            steer = np.array([0.0, 0.0, SPEED_M_S]) if aim is None else 2.0 * (aim - hand)
            arrived = arrived or aim is not None and np.linalg.norm(aim - hand) < THERE_M
            if arrived:
                steer = np.zeros(3)
            speed = np.linalg.norm(steer)
            velocity = (steer * min(1.0, SPEED_M_S / speed) if speed > 0 else steer) + self.noise.next()[:3]
            velocity *= min(1.0, 0.2 / np.linalg.norm(velocity))  # within the contract's bound
            command = msgs.user_command_t()
            command.utime, command.velocity, command.grasp_velocity, command.source = (
                self.rig.sim.now, velocity.tolist(), grasp_velocity, "test")
            self.rig.sim.publish("USER_COMMAND", command)
            self.rig.sim.run_for(COMMAND_PERIOD_S)


def reach_grasp_lift(mode: str, seed: int = 3) -> tuple[float, list[msgs.assist_status_t]]:
    """The cube's height gain after the attempt, and the assist's statuses."""
    rig = ServoRig(ServoParams(), EmulatorParams(scene="arat_cube_50mm", start_pose="neutral"),
                   [(Assist, AssistParams(mode=mode)), (SimObjects, SimObjectsParams(position_noise_m=0.003))])
    statuses = []
    rig.sim.tap("ASSIST_STATUS", lambda channel, data, now: statuses.append(msgs.assist_status_t.decode(data)))
    try:
        rig.sim.run_for(0.5)  # sim_objects' first OBJECTS
        user = User(rig, seed)
        user.drive(AIM + [0.0, 0.0, 0.1], 0.0, 3.0)  # over the cube
        user.drive(AIM, 0.0, 3.0)  # down to it
        user.drive(AIM, 0.8, 2.0)  # close
        user.drive(None, 0.3, 2.0)  # lift, still asking to close
        return rig.rig.truth("cube_50mm").position[2] - CUBE[2], statuses
    finally:
        rig.sim.close()


SEEDS = range(1, 6)


@pytest.mark.slow
def test_ait_grasps_the_roughly_pointed_at_cube_and_direct_control_does_not():
    """Five users (seeds) each way: most grasp and lift the cube under AIT (all five when written),
    hardly any in direct control (one)."""
    ait = [reach_grasp_lift("ait", seed) for seed in SEEDS]
    dc = [reach_grasp_lift("dc", seed)[0] for seed in SEEDS]
    lifted_ait = [lifted > 0.1 for lifted, _ in ait]
    lifted_dc = [lifted > 0.1 for lifted in dc]
    print(f"lifted under AIT {lifted_ait}, in direct control {lifted_dc}")
    assert sum(lifted_ait) >= 4 and sum(lifted_dc) <= 1
    for (_, statuses), ok in zip(ait, lifted_ait):
        if ok:  # the assistance did it: preshaped, took over near the grasp, squeezed
            states = {s.hand_assist for s in statuses}
            assert {msgs.assist_status_t.HAND_PRESHAPE, msgs.assist_status_t.HAND_SQUEEZE} <= states
            assert min(s.alpha for s in statuses) < 0.5
