"""The trials service in lockstep with the real emulator, servo and assist: scenes set through
SIM_CONTROL, the subject instructed, the trial's clock; marks without a simulator."""

import numpy as np
import pytest

from ait import msgs
from ait.runtime import Lockstep, ParamError
from services.assist import Assist
from services.emulator import Emulator
from services.emulator.service import EmulatorParams
from services.servo import Servo
from services.servo.service import ServoParams
from services.trials import Trials
from services.trials.service import TrialsParams

E, T = msgs.trial_event_t, msgs.task_t
# Short pauses: the tests are about the sequence; and no user in these rigs to wait for.
FAST = dict(settle_s=0.3, inter_trial_s=0.3, wait_for_user_s=0.0)


class TrialsRig:
    """Emulator (neutral start), servo, assist (direct control) and trials; everything the trials
    service says and the emulator answers, kept in order."""

    def __init__(self, emulator: bool = True, servo: ServoParams | None = None, **params):
        self.sim = Lockstep(seed=2)
        if emulator:
            self.sim.add(Emulator, EmulatorParams(start_pose="neutral"))
            self.servo = self.sim.add(Servo, servo)
            self.sim.add(Assist)
        self.trials: Trials = self.sim.add(Trials, TrialsParams(**{**FAST, **params}))
        self.said: list[tuple[str, int, object]] = []  # (channel, utime, message)
        self.truth: msgs.sim_truth_t | None = None
        types = {"TRIAL_EVENT": msgs.trial_event_t, "TASK": msgs.task_t, "SIM_CONTROL": msgs.sim_control_t,
                 "SIM_EVENT": msgs.sim_event_t}
        for channel, kind in types.items():
            self.sim.tap(channel, lambda ch, data, now, kind=kind: self.said.append((ch, now, kind.decode(data))))
        self.sim.tap("SIM_TRUTH", lambda ch, data, now: setattr(self, "truth", msgs.sim_truth_t.decode(data)))
        self.sim.start()

    def run_until_done(self, limit_s: float) -> None:
        self.sim.run_for(limit_s, stop_when=lambda: self.trials.done)
        assert self.trials.done, f"not done within {limit_s} s"

    def on(self, channel: str) -> list:
        return [msg for ch, _, msg in self.said if ch == channel]

    def lose_commands_for(self, seconds: float) -> None:
        """The servo's WAM_COMMANDs go nowhere for ``seconds``: the arm's watchdog faults."""
        publish = self.servo.ctx.publish
        self.servo.ctx.publish = lambda channel, msg: None if channel == "WAM_COMMAND" else publish(channel, msg)
        self.sim.run_for(seconds)
        self.servo.ctx.publish = publish

    def instructions(self) -> list[msgs.task_t]:
        """TASK without its repeats."""
        tasks = self.on("TASK")
        return [t for i, t in enumerate(tasks) if i == 0 or t.encode() != tasks[i - 1].encode()]

    def events(self) -> list[tuple[int, int, float, str]]:
        return [(e.trial_id, e.event, round(e.elapsed_s, 2), e.detail) for e in self.on("TRIAL_EVENT")]

    def position(self, name: str) -> np.ndarray:
        return np.array(next(o.position for o in self.truth.objects if o.name == name))


@pytest.fixture
def rig():
    rigs = []

    def build(**params) -> TrialsRig:
        rigs.append(TrialsRig(**params))
        return rigs[-1]

    yield build
    for each in rigs:
        each.sim.close()


def test_arat_trials_are_set_up_instructed_and_time_out_at_the_limit(rig):
    r = rig(protocol="arat", object="cube_50mm", trials=2, time_limit_s=1.5, mode="dc")
    r.sim.run_for(1.0)
    assert [c.op for c in r.on("SIM_CONTROL")] == [msgs.sim_control_t.OP_RESET]
    assert r.on("SIM_CONTROL")[0].scene == "arat_cube_50mm" and all(a.accepted for a in r.on("SIM_EVENT"))
    assert r.position("cube_50mm")[1] > 0.0 > r.position("platform")[1], "object on the left, platform right"
    r.run_until_done(10.0)
    events = r.events()
    assert events == [(0, E.EVENT_START, 0.0, "arat_cube_50mm"), (0, E.EVENT_TIMEOUT, 1.5, ""),
                      (1, E.EVENT_START, 0.0, "arat_cube_50mm"), (1, E.EVENT_TIMEOUT, 1.5, "")]
    assert {e.mode for e in r.on("TRIAL_EVENT")} == {"dc"} and {e.protocol for e in r.on("TRIAL_EVENT")} == {"arat"}
    tasks = [(t.trial_id, t.action) for t in r.instructions()]
    assert tasks == [(0, T.ACTION_REST), (0, T.ACTION_TRANSPORT), (0, T.ACTION_RETURN),
                     (1, T.ACTION_REST), (1, T.ACTION_TRANSPORT), (1, T.ACTION_RETURN), (1, T.ACTION_REST)]
    transport = r.instructions()[1]
    assert transport.object == "cube_50mm"
    assert transport.destination == pytest.approx([0.5, -0.5, 0.1 + 0.025]), "standing on the platform's centre"
    assert [rec.summary.outcome for rec in r.trials.records] == [E.EVENT_TIMEOUT] * 2
    said = len(r.said)
    r.sim.run_for(2.0)
    assert len(r.said) == said, "after the last trial it stays idle"


def test_multi_object_blocks_go_10_to_31_cm_apart_and_one_is_named(rig):
    r = rig(protocol="multi_object", object="", trials=3, time_limit_s=0.5)
    starts = []
    r.sim.tap("TRIAL_EVENT", lambda ch, data, now: starts.append(
        (r.position("block_yellow"), r.position("block_wood"))) if msgs.trial_event_t.decode(data).event == 0 else None)
    r.run_until_done(10.0)
    separations = [np.linalg.norm((a - b)[:2]) for a, b in starts]
    assert len(starts) == 3 and all(0.10 <= s <= 0.31 for s in separations)
    assert len({round(s, 3) for s in separations}) == 3, "a new configuration each trial"
    lifts = [t for t in r.instructions() if t.action == T.ACTION_GRASP_LIFT]
    assert len(lifts) == 3 and {t.object for t in lifts} <= {"block_yellow", "block_wood"}
    assert all(t.lift_height == pytest.approx(0.10) for t in lifts)
    ops = [c.op for c in r.on("SIM_CONTROL")][:5]
    C = msgs.sim_control_t
    assert ops == [C.OP_RESET, C.OP_REMOVE, C.OP_REMOVE, C.OP_SPAWN, C.OP_SPAWN]


def test_box_and_blocks_puts_a_block_that_fell_off_the_table_back_left_of_the_partition(rig):
    r = rig(protocol="box_and_blocks", trials=1, time_limit_s=6.0, replace_s=0.5)
    r.sim.run_for(1.0)
    assert r.position("block")[1] > r.position("partition")[1] + 0.1, "on the left of the partition"
    push = msgs.sim_control_t()
    push.request_id, push.op, push.name = 99, msgs.sim_control_t.OP_PLACE, "block"
    push.position, push.orientation = [0.5, 0.6, 0.2], [0.0, 0.0, 0.0, 1.0]  # beyond the table's edge
    r.sim.publish("SIM_CONTROL", push)
    r.sim.run_for(2.0)
    assert -0.1 < r.position("block")[1] - r.position("partition")[1] - 0.185 < 0.07, "put back left of the partition"
    assert r.position("block")[2] == pytest.approx(0.0375, abs=0.002), "standing on the table"
    r.run_until_done(10.0)
    assert [t.action for t in r.instructions()] == [T.ACTION_REST, T.ACTION_TRANSPORT, T.ACTION_REST,
                                                T.ACTION_TRANSPORT, T.ACTION_RETURN, T.ACTION_REST]
    assert r.events() == [(0, E.EVENT_START, 0.0, "box_and_blocks"), (0, E.EVENT_TIMEOUT, 6.0, "0 transfers")]
    transport = r.instructions()[1]
    assert transport.destination[1] < r.position("partition")[1] and transport.destination[2] > 0.152 + 0.1


class Typed:
    """Stands in for the stdin reader: the lines a test types."""

    def __init__(self):
        self.waiting: list[str] = []

    def lines(self) -> list[str]:
        lines, self.waiting = self.waiting, []
        return lines


def test_marks_score_a_trial_on_hardware_without_a_simulator(rig):
    r = rig(emulator=False, marks=True, trials=1, mode="ait")
    r.trials.reader = typed = Typed()
    r.sim.run_for(1.0)
    typed.waiting += ["g", "d slipped", "banana", "G", "s"]
    r.run_until_done(1.0)
    assert not r.on("SIM_CONTROL"), "the scene is set by hand"
    kinds = [(event, detail) for _, event, _, detail in r.events()]
    assert kinds == [(E.EVENT_START, "arat_cube_50mm"), (E.EVENT_MARK, "g"), (E.EVENT_GRASP, ""),
                     (E.EVENT_MARK, "d slipped"), (E.EVENT_DROP, "slipped"), (E.EVENT_MARK, "G"),
                     (E.EVENT_GRASP, ""), (E.EVENT_MARK, "s"), (E.EVENT_SUCCESS, "")]
    summary = r.trials.records[0].summary
    assert summary.outcome == E.EVENT_SUCCESS and summary.drops == 1


def test_a_mode_label_the_assist_contradicts_degrades_the_heartbeat(rig):
    r = rig(emulator=False, marks=True, mode="ait")
    r.trials.reader = Typed()
    status = msgs.assist_status_t()
    status.mode = msgs.assist_status_t.MODE_DC
    r.sim.publish("ASSIST_STATUS", status)
    host = r.sim.hosts[0]
    assert host.state == msgs.heartbeat_t.STATE_DEGRADED and "the assist runs dc" in host.detail


def test_a_trial_waits_for_the_user_and_its_instruction_is_repeated_for_one_who_starts_late(rig):
    r = rig(trials=1, time_limit_s=3.0, wait_for_user_s=0.5, repeat_task_s=1.0)
    r.sim.run_for(3.0)
    host = r.sim.hosts[-1]
    assert r.events() == [], "no START while nobody sends a USER_COMMAND"
    assert host.state == msgs.heartbeat_t.STATE_DEGRADED and "the user is not there" in host.detail
    r.sim.publish("USER_COMMAND", msgs.user_command_t())
    r.sim.run_for(0.1)
    assert [e[1] for e in r.events()] == [E.EVENT_START] and host.state == msgs.heartbeat_t.STATE_RUNNING
    r.run_until_done(5.0)
    transports = [(now, t) for ch, now, t in r.said if ch == "TASK" and t.action == T.ACTION_TRANSPORT]
    assert len(transports) == 3, "given at START, then again 1 s and 2 s later, until the 3 s time-out"
    assert [now - transports[0][0] for now, _ in transports] == [0, 1_000_000, 2_000_000]
    assert len({t.encode() for _, t in transports}) == 1, "a repeat is the instruction unchanged, its utime too"


def test_a_trial_the_arm_faults_in_is_aborted_and_run_again_once_the_servo_cleared_the_fault(rig):
    r = rig(trials=1, time_limit_s=2.0, servo=ServoParams(clear_watchdog_faults=True))
    r.sim.run_for(1.0)
    r.lose_commands_for(0.08)
    r.run_until_done(10.0)
    events = r.events()
    assert [(trial, event) for trial, event, _, _ in events] == [
        (0, E.EVENT_START), (0, E.EVENT_ABORTED), (0, E.EVENT_START), (0, E.EVENT_TIMEOUT)], "the same trial again"
    assert events[1][3].startswith("arm faulted: no WAM_COMMAND for")
    assert [rec.summary.outcome for rec in r.trials.records] == [E.EVENT_TIMEOUT], "the aborted attempt is no trial"
    assert r.trials.ctx.metrics["trials_aborted"] == 1
    actions = [t.action for t in r.instructions()]
    assert actions[:5] == [T.ACTION_REST, T.ACTION_TRANSPORT, T.ACTION_REST, T.ACTION_REST, T.ACTION_TRANSPORT], \
        "told to stop at the abort, and to rest as the trial is set up again"


def arm_state(safety: int, reason: str = "") -> msgs.wam_state_t:
    state = msgs.wam_state_t()
    state.safety, state.safety_reason = safety, reason
    return state


def test_on_hardware_an_aborted_trial_waits_for_the_operator_to_reset_the_arm(rig):
    """In simulation the scene's reset puts the arm back too; on hardware (marks) a person resets it."""
    r = rig(emulator=False, marks=True, trials=1, mode="ait")
    r.trials.reader = Typed()
    r.sim.run_for(0.5)
    r.sim.publish("ARM_STATE", arm_state(msgs.wam_state_t.SAFETY_FAULT_VELOCITY, "J4 at 2.10 rad/s (limit 2.00)"))
    r.sim.run_for(3.0)
    host = r.sim.hosts[-1]
    assert [e[1] for e in r.events()] == [E.EVENT_START, E.EVENT_ABORTED], "no start on a faulted arm"
    assert r.events()[1][3] == "arm faulted: J4 at 2.10 rad/s (limit 2.00)"
    assert host.state == msgs.heartbeat_t.STATE_DEGRADED and "trial 0: the arm is faulted (J4 at" in host.detail
    r.sim.publish("ARM_STATE", arm_state(msgs.wam_state_t.SAFETY_ACTIVE))
    r.sim.run_for(0.1)
    assert [e[1] for e in r.events()] == [E.EVENT_START, E.EVENT_ABORTED, E.EVENT_START]
    assert host.state == msgs.heartbeat_t.STATE_RUNNING


def test_aborts_in_a_row_end_the_run_for_a_person_to_look(rig):
    r = rig(trials=3, time_limit_s=2.0, max_aborts=1, servo=ServoParams(clear_watchdog_faults=True))
    r.sim.run_for(1.0)
    r.lose_commands_for(0.08)
    r.sim.run_for(3.0)
    host = r.sim.hosts[-1]
    assert [e[1] for e in r.events()] == [E.EVENT_START, E.EVENT_ABORTED] and r.trials.done
    assert host.state == msgs.heartbeat_t.STATE_DEGRADED and "1 aborted attempts in a row" in host.detail
    assert r.trials.records == []


@pytest.mark.parametrize("params, message", [
    (dict(protocol="arat", object="cube_50mm", trials=0), "trials: must be positive, not 0"),
    (dict(protocol="arat", object="cube_50mm", time_limit_s=0.0), "time_limit_s: must be positive"),
    (dict(protocol="arat", object="cube_50mm", grasp_s=float("nan")), "grasp_s: must be a duration >= 0, not nan"),
    (dict(protocol="arat", object="cube_50mm", let_go_s=-0.1), "let_go_s: must be a duration >= 0"),
    (dict(protocol="arat", object="cube_500mm"), "object: no ARAT scene for 'cube_500mm'"),
    (dict(protocol="arat", object="cube_50mm", repeat_task_s=0.0), "repeat_task_s: must be positive"),
    (dict(protocol="arat", object="cube_50mm", max_aborts=0), "max_aborts: must be positive"),
    (dict(protocol="arat", object="cube_50mm", wait_for_user_s=-1.0), "wait_for_user_s: must be a duration >= 0"),
])
def test_parameters_it_cannot_use_are_refused(params, message):
    with pytest.raises(ParamError, match=message):
        TrialsParams(**params)


def test_an_emulator_still_starting_is_asked_again_quietly_and_then_reported():
    rig = TrialsRig(emulator=False)
    rig.sim.run_for(2.5)
    assert rig.sim.hosts[0].state == msgs.heartbeat_t.STATE_RUNNING, "the first request went out too early"
    assert sum(ch == "SIM_CONTROL" and m.op == msgs.sim_control_t.OP_RESET for ch, _, m in rig.said) == 2
    rig.sim.run_for(2.0)
    assert rig.sim.hosts[0].state == msgs.heartbeat_t.STATE_DEGRADED
    assert "the emulator does not answer SIM_CONTROL" in rig.sim.hosts[0].detail
    rig.sim.close()
