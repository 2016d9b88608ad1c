"""Break-away on the rig (lockstep, emulator and servo): a user who pushes away from the grasp the
assistance leads to gets control back within the low-pass and hold times, and the hand then
follows the user."""

import numpy as np

from ait import msgs
from services.assist import Assist
from services.assist.arbitration import BreakAwayParams
from services.assist.params import AssistParams
from services.emulator.service import EmulatorParams
from services.servo.params import ServoParams
from services.sim_objects import SimObjects
from services.sim_objects.service import SimObjectsParams
from tests.services.assist.test_ait_grasp import COMMAND_PERIOD_S, CUBE
from tests.services.servo.conftest import ServoRig, grasp

PARAMS = AssistParams(mode="ait", breakaway=BreakAwayParams(hold_s=0.5))
# the push's low-pass (0.3 s) reaches 0.08 of its 0.12 m/s after 0.3 ln 3 = 0.33 s; then the hold
STATED_S = 0.3 * np.log(3.0) + PARAMS.breakaway.hold_s


def command(now: int, velocity) -> msgs.user_command_t:
    msg = msgs.user_command_t()
    msg.utime, msg.velocity, msg.grasp_velocity, msg.source = now, list(velocity), 0.0, "test"
    return msg


def test_pushing_away_from_the_assistance_breaks_away_within_the_stated_time():
    rig = ServoRig(ServoParams(), EmulatorParams(scene="arat_cube_50mm", start_pose="neutral"),
                   [(Assist, PARAMS), (SimObjects, SimObjectsParams())])
    statuses = []
    rig.sim.tap("ASSIST_STATUS", lambda channel, data, now: statuses.append(msgs.assist_status_t.decode(data)))
    try:
        rig.sim.run_for(0.5)
        above = CUBE + [0.0, 0.0, 0.03 + 0.08]  # in the top envelope, halfway down
        for _ in range(round(4.0 / COMMAND_PERIOD_S)):  # there, then still: the assistance leads on
            hand = grasp(rig.last())[:3, 3]
            rig.sim.publish("USER_COMMAND", command(rig.sim.now, np.clip(2.0 * (above - hand), -0.1, 0.1)))
            rig.sim.run_for(COMMAND_PERIOD_S)
        assert statuses[-1].in_envelope and statuses[-1].alpha < 0.9 and not statuses[-1].breakaway
        pushed_at = rig.sim.now
        grasp_at = CUBE + [0.0, 0.0, 0.03]
        for _ in range(round(2.0 / COMMAND_PERIOD_S)):  # straight away from the grasp, at 0.12 m/s
            away = grasp(rig.last())[:3, 3] - grasp_at
            rig.sim.publish("USER_COMMAND", command(rig.sim.now, 0.12 * away / np.linalg.norm(away)))
            rig.sim.run_for(COMMAND_PERIOD_S)
        broke = next(s for s in statuses if s.utime > pushed_at and s.breakaway)
        assert (broke.utime - pushed_at) / 1e6 <= STATED_S + 2 * COMMAND_PERIOD_S
        assert all(s.alpha == 1.0 for s in statuses if s.utime >= broke.utime)
        start, end = grasp(rig.states[-251])[:3, 3], grasp(rig.last())[:3, 3]
        assert np.linalg.norm(end - start) / 0.5 > 0.1, "the hand follows the user's push"
    finally:
        rig.sim.close()
