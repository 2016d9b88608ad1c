"""The emulator behaves like the hardware on the hardware channels (lockstep, real PyBullet)."""

import math
import re

import numpy as np
import pytest

from ait import msgs
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose
from ait.runtime import Lockstep
from services.emulator import Emulator
from services.emulator.safety import ACTIVE, FAULT_TIMEOUT, FAULT_VELOCITY, IDLE
from services.emulator.service import EmulatorParams
from tests.fixtures.services import JointHold

NEUTRAL = EmulatorParams(scene="empty", start_pose="neutral")
DESCRIPTION = load_description()


def grasp_position(state: msgs.wam_state_t) -> np.ndarray:
    return grasp_pose(DESCRIPTION, np.array(state.position))[:3, 3]


def command(torque=(0.0,) * 7, reset=False) -> msgs.wam_command_t:
    msg = msgs.wam_command_t()
    msg.torque, msg.reset_fault = list(torque), reset
    return msg


def test_rates_of_the_hardware_channels(rig_with):
    rig = rig_with(NEUTRAL)
    rig.sim.run_for(1.0)
    counts = {channel: len(rig.received[channel]) for channel in ("WAM_STATE", "WAM_FT", "HAND_STATE", "SIM_TRUTH")}
    assert counts == {"WAM_STATE": 500, "WAM_FT": 500, "HAND_STATE": 50, "SIM_TRUTH": 50}


def test_gravity_compensation_from_the_model_holds_the_pose_and_zero_torque_lets_it_fall(rig_with):
    rig = rig_with(NEUTRAL, JointHold)
    hold = rig.others[0]
    hold.target = DESCRIPTION.arm.neutral_rad  # settle (the arm sank a little before the first command)
    rig.sim.run_for(1.5)
    hold.target = None  # gravity compensation alone from here on
    start = grasp_position(rig.last("WAM_STATE"))
    rig.sim.run_for(2.0)
    held = rig.last("WAM_STATE")
    assert held.safety == ACTIVE
    assert np.linalg.norm(grasp_position(held) - start) < 0.002

    hold.zero_torque = True
    rig.sim.run_for(0.3)
    assert np.linalg.norm(grasp_position(rig.last("WAM_STATE")) - start) > 0.05


def test_an_idle_arm_sinks_slowly_under_its_shorted_motors(rig_with):
    rig = rig_with(NEUTRAL)
    rig.sim.run_for(1.0)
    state = rig.last("WAM_STATE")
    assert state.safety == IDLE
    assert 0.0 < max(map(abs, state.velocity)) < 0.5 * min(DESCRIPTION.arm.velocity_limits_rad_s)


def test_silence_faults_the_arm_within_the_watchdog_time(rig_with):
    rig = rig_with(NEUTRAL, JointHold)
    rig.sim.run_for(0.5)
    rig.others[0].silent = True  # the controller stops answering
    silent_from = rig.sim.now
    rig.sim.run_for(0.2)
    faults = [s for s in rig.received["WAM_STATE"] if s.utime > silent_from and s.safety == FAULT_TIMEOUT]
    assert faults, "no timeout fault"
    assert (faults[0].utime - silent_from) / 1e3 == pytest.approx(52, abs=2.1)  # 50 ms + one period
    assert "no WAM_COMMAND for" in faults[0].safety_reason


def test_over_speed_faults_and_the_shorted_motors_then_damp_the_motion(rig_with):
    rig = rig_with(NEUTRAL)
    rig.sim.run_for(0.05)
    for _ in range(100):  # full torque on the wrist twist, which spins up at once
        rig.sim.publish("WAM_COMMAND", command((0, 0, 0, 0, 0, 0, 6.0)))
        rig.sim.run_for(0.002)
        if rig.last("WAM_STATE").safety == FAULT_VELOCITY:
            break
    fault = rig.last("WAM_STATE")
    assert fault.safety == FAULT_VELOCITY
    # "J7 at 2.61 rad/s (limit 2.50)", or J5, which the spinning wrist drags along
    assert re.fullmatch(r"J[57] at -?\d\.\d\d rad/s \(limit 2\.50\)", fault.safety_reason)
    rig.sim.run_for(0.3)
    assert max(map(abs, rig.last("WAM_STATE").velocity)) < 0.5 * min(DESCRIPTION.arm.velocity_limits_rad_s)

    rig.sim.publish("WAM_COMMAND", command(reset=True))
    rig.sim.run_for(0.004)
    assert rig.last("WAM_STATE").safety == IDLE


def test_bad_commands_are_refused_counted_and_move_nothing(rig_with):
    rig = rig_with(NEUTRAL, JointHold)
    rig.others[0].target = DESCRIPTION.arm.neutral_rad
    rig.sim.run_for(0.5)
    before = grasp_position(rig.last("WAM_STATE"))
    nan = command((0, math.nan, 0, 0, 0, 0, 0)).encode()
    for payload in (nan, nan[:-9], b"\x00" * 40):
        for _ in range(50):
            rig.sim.publish("WAM_COMMAND", payload)
    hand = msgs.hand_command_t()
    hand.mode = [msgs.hand_command_t.MODE_POSITION] * 4
    hand.value = [9.0, 0, 0, 0]  # beyond the finger's range
    rig.sim.publish("HAND_COMMAND", hand)
    rig.sim.run_for(0.5)
    host = rig.sim.hosts[0]
    assert host.rejects[("WAM_COMMAND", "non-finite torque")] == 50
    assert host.rejects[("WAM_COMMAND", "truncated or malformed")] == 50
    assert host.rejects[("WAM_COMMAND", "wrong fingerprint")] == 50
    assert host.rejects[("HAND_COMMAND", "position value out of range")] == 1
    assert np.linalg.norm(grasp_position(rig.last("WAM_STATE")) - before) < 0.002
    assert rig.last("WAM_STATE").safety == ACTIVE
    assert max(rig.last("HAND_STATE").inner) < 0.01


def test_the_gui_without_a_display_is_refused_at_start(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    with Lockstep() as sim:
        sim.add(Emulator, EmulatorParams(gui=True))
        with pytest.raises(RuntimeError, match="needs a display"):
            sim.start()


def test_a_command_computed_before_a_reset_is_not_applied_to_the_arm_the_reset_moved(rig_with):
    """In real time the servo's answer to the last state before a reset arrives after it: applied to
    the arm at its new pose (and activating it), those torques faulted it for over-speed."""
    from tests.services.emulator.test_grasp import sim_control

    rig = rig_with(NEUTRAL, JointHold)
    rig.others[0].target = DESCRIPTION.arm.neutral_rad
    rig.sim.run_for(0.5)
    before_reset = rig.last("WAM_STATE")
    assert before_reset.safety == ACTIVE
    rig.others[0].silent = True
    rig.sim.publish("SIM_CONTROL", sim_control(msgs.sim_control_t.OP_RESET))
    stale = command((0, 0, 0, 0, 0, 0, 6.0))  # full torque on the wrist twist
    stale.state_utime = before_reset.utime
    servo = next(host for host in rig.sim.hosts if host.service is rig.others[0])  # the arm takes its commands
    stale.publisher, stale.publisher_id = servo.name, servo.start_id  # from this one
    for _ in range(20):
        rig.sim.publish("WAM_COMMAND", stale)
        rig.sim.run_for(0.002)
    after = rig.last("WAM_STATE")
    assert after.safety == IDLE and abs(after.velocity[6]) < 0.1, "the wrist was not spun up"
    assert rig.emulator.ctx.metrics["stale_commands"] == 20
    fresh = command()
    fresh.state_utime = after.utime
    fresh.publisher, fresh.publisher_id = stale.publisher, stale.publisher_id
    rig.sim.publish("WAM_COMMAND", fresh)
    rig.sim.run_for(0.002)
    assert rig.last("WAM_STATE").safety == ACTIVE, "a command computed after the reset activates the arm"


@pytest.mark.parametrize("now_us, simulated_to_us, periods", [
    (10_000, 10_000, 1),  # on time: the physics is at this deadline
    (10_900, 10_000, 1),  # late by less than half a period
    (12_000, 10_000, 2),  # one deadline skipped
    (13_200, 10_000, 3),
    (60_000, 10_000, 5),  # a stall: at most MAX_CATCH_UP_PERIODS
])
def test_a_late_step_simulates_the_periods_its_runner_skipped(now_us, simulated_to_us, periods):
    from services.emulator.service import periods_due

    assert periods_due(now_us, simulated_to_us, 2_000) == periods
