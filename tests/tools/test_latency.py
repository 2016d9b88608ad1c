"""``ait latency``: per-hop latencies from the causes each message names, against hand-made logs
and a lockstep rig's."""

from dataclasses import dataclass

import lcm
import pytest

from ait import msgs
from ait.cli import main
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from ait.tools.latency import HORIZON_US, Hops, Waiting, hop_figures, measure


@dataclass
class Event:
    channel: str
    timestamp: int
    data: bytes


def message(msg_type, **fields):
    msg = msg_type()
    for name, value in fields.items():
        setattr(msg, name, value)
    return msg


def chain(bin_us: int, t0: int) -> list[Event]:
    """One bin's chain, arrivals in us from ``t0``: bin 0, command +300, target +500, torque
    +2500, the state that applied it +4500, and the state before the torque at +2400."""
    return [
        Event("NEURAL_BINS", t0, message(msgs.neural_bins_t, utime=bin_us).encode()),
        Event("USER_COMMAND", t0 + 300, message(msgs.user_command_t, utime=bin_us).encode()),
        Event("SERVO_TARGET", t0 + 500, message(msgs.servo_target_t, utime=t0 + 450, cause_utime=bin_us).encode()),
        Event("WAM_STATE", t0 + 2400, message(msgs.wam_state_t, utime=t0 + 2390).encode()),
        Event("WAM_COMMAND", t0 + 2500, message(msgs.wam_command_t, utime=t0 + 2480, cause_utime=bin_us,
                                                 state_utime=t0 + 2390).encode()),
        Event("WAM_STATE", t0 + 4500, message(msgs.wam_state_t, utime=t0 + 4490, command_utime=t0 + 2480).encode()),
    ]


def test_every_hop_is_timed_from_the_cause_its_message_names():
    figures = {(f.upstream, f.downstream): f for f in measure(chain(1_000, 10_000) + chain(31_000, 40_000))}
    expected_ms = {("NEURAL_BINS", "USER_COMMAND"): 0.3, ("USER_COMMAND", "SERVO_TARGET"): 0.2,
                   ("SERVO_TARGET", "WAM_COMMAND"): 2.0, ("WAM_COMMAND", "WAM_STATE"): 2.0,
                   ("NEURAL_BINS", "WAM_COMMAND"): 2.5, ("NEURAL_BINS", "WAM_STATE"): 4.5,
                   ("WAM_STATE", "WAM_COMMAND"): 0.1}
    assert {hop: (f.count, f.p50_ms, f.max_ms) for hop, f in figures.items()} == \
        {hop: (2, pytest.approx(ms), pytest.approx(ms)) for hop, ms in expected_ms.items()}


def test_only_the_first_answer_counts():
    events = chain(1_000, 10_000)
    again = message(msgs.wam_command_t, utime=13_480, cause_utime=1_000)  # the same target, the next step
    events.append(Event("WAM_COMMAND", 13_500, again.encode()))
    figures = {(f.upstream, f.downstream): f for f in measure(events)}
    assert figures["SERVO_TARGET", "WAM_COMMAND"].count == figures["NEURAL_BINS", "WAM_COMMAND"].count == 1


def test_objects_are_timed_to_their_frame_and_to_the_next_target():
    hops = Hops()
    hops.add("CAMERA_RGBD", 0, message(msgs.camera_rgbd_t, utime=5))
    hops.add("OBJECTS", 40_000, message(msgs.objects_t, frame_utime=5))
    hops.add("SERVO_TARGET", 52_000, message(msgs.servo_target_t, cause_utime=7))
    figures = {(f.upstream, f.downstream): f.p50_ms for f in hop_figures(hops)}
    assert figures == {("CAMERA_RGBD", "OBJECTS"): 40.0, ("OBJECTS", "SERVO_TARGET"): 12.0}


def test_what_waits_longer_than_the_horizon_is_forgotten():
    waiting = Waiting()
    waiting.put(1, 0)
    waiting.put(2, HORIZON_US + 1)
    assert waiting.take(1) is None and waiting.take(2) == (HORIZON_US + 1, None)


def test_a_lockstep_rig_takes_one_control_period_from_torque_to_the_state_that_applied_it(tmp_path, capsys):
    log = tmp_path / "rig.lcmlog"
    config = RigConfig(services=("emulator", "servo", "assist", "teleop"), objects_from="none").updated(
        {"teleop": {"script_path": "teleop/reach_and_grasp.yaml"}}, "test")
    with compose(config, record=log) as sim:
        sim.run_for(2.0)
    events = lcm.EventLog(str(log), "r")
    figures = {(f.upstream, f.downstream): f for f in measure(events)}
    events.close()
    assert figures["USER_COMMAND", "SERVO_TARGET"].max_ms == 0.0, "assist answers each command at once"
    assert figures["WAM_STATE", "WAM_COMMAND"].max_ms == 0.0, "the servo answers each state at once"
    applied = figures["WAM_COMMAND", "WAM_STATE"]
    assert applied.p50_ms == applied.max_ms == 2.0, "a torque is applied in the next 2 ms step"
    assert main(["latency", str(log)]) == 0
    assert "WAM_COMMAND -> WAM_STATE" in capsys.readouterr().out
