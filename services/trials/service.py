"""The experimenter: sets each trial's scene, instructs the subject, scores, reports TRIAL_EVENTs.

A trial: the protocol's scene is loaded (SIM_CONTROL OP_RESET, which also puts the arm at the
emulator's start pose: run it with ``start_pose=neutral``, the paper's start) and its objects put
where the protocol says (OP_REMOVE + OP_SPAWN); once the emulator has accepted every request and
``settle_s`` has passed, and while the rig is ready (the user there, a USER_COMMAND within
``wait_for_user_s``: a subject, decoder or teleop not yet up would miss the start; the arm not
faulted), TRIAL_EVENT START and the TASK go out, and the scene's truth is judged
(:mod:`.scoring`) until SUCCESS, FAILURE or TIMEOUT at ``time_limit_s``. Then TASK RETURN for
``inter_trial_s``, and the next trial; after the last, TASK REST and the service stays idle. A
runner counts the terminal events (SUCCESS, FAILURE, TIMEOUT): one per trial. The instruction in
force is sent again every ``repeat_task_s``, unchanged (its own utime), so that a user who starts or
restarts mid-trial hears it; a receiver acts on an instruction once.

Events beyond the message's own comments:
- every event's ``elapsed_s`` is from the trial's START, whose ``detail`` is the scene loaded;
- Box and Blocks has no SUCCESS: every trial ends with TIMEOUT at the limit (``detail``
  "N transfers") and its score is the count of TRANSFERs; after each transfer the subject is told
  REST, the block put back at a random place left of the partition (also when it fell off the
  table), and after ``replace_s`` the TRANSPORT is given again;
- FAILURE ``detail``: "out of reach" (dropped where it cannot be grasped again), "grasped X, not Y"
  (multi-object), or the experimenter's note;
- ABORTED: the rig stopped the trial ("arm faulted: ...", the WAM's safety): no outcome, the subject
  is told REST and the trial runs again under the same id once the arm is back (a watchdog fault
  the servo clears itself where ``clear_watchdog_faults`` allows, anything else an operator's reset);
  ``max_aborts`` in a row end the run, for a person to look;
- with ``marks`` (hardware: no SIM_TRUTH, no SIM_CONTROL; the scene is set by hand between trials)
  each line typed on stdin is a mark (:mod:`.marks`): EVENT_MARK with the line in ``detail``, then
  the event its key names with the note as ``detail``.

``mode`` is only a label copied into TRIAL_EVENT (the subject is never told); when the assist's
ASSIST_STATUS says otherwise the heartbeat says DEGRADED.
"""

from dataclasses import dataclass

import numpy as np

from ait import msgs
from ait.contract import ARM_FAULTS
from ait.model_library import Placement, scene_names
from ait.robot.grip import fingers_touching
from ait.runtime import Input, ParamError, Periodic, Service, Trouble, param
from ait.trial_summary import TERMINAL, TrialSummary, summarize
from services.trials.marks import HELP, LineReader, mark_from_line
from services.trials.protocols import (
    ARAT_OBJECTS,
    PROTOCOLS,
    Layout,
    TrialPlan,
    multi_object_blocks,
    near_side,
    plan_trial,
)
from services.trials.scoring import EVENT_NAMES, Event, Rules, Scorer, Seen

E, C, T = msgs.trial_event_t, msgs.sim_control_t, msgs.task_t
MODES = ("ait", "dc")


@dataclass(frozen=True)
class TrialsParams:
    protocol: str = param("arat", f"the task: {', '.join(PROTOCOLS)}")
    object: str = param("cube_50mm", f"arat: the object ({', '.join(ARAT_OBJECTS)}); multi_object: the block "
                                     f"to name ('' a random one each trial); box_and_blocks: unused")
    trials: int = param(3, "trials in the run (the paper: three per object and mode)")
    time_limit_s: float = param(120.0, "a trial not ended by then times out (the paper: two minutes)")
    mode: str = param("dc", "label copied into TRIAL_EVENT.mode (ait or dc); the subject is never told")
    reference_height_m: float = param(0.05, "LIFT: the held object's bottom this high above the table")
    lift_height_m: float = param(0.10, "multi_object: TASK's lift height (above the reference height)")
    carry_height_m: float = param(0.12, "box_and_blocks: TASK's destination this high above the partition's top")
    separation_m: tuple[float, float] = param((0.10, 0.31), "multi_object: range of the blocks' distance")
    reach_m: float = param(0.95, "an object loose beyond this horizontal distance from the base is out of reach")
    grasp_s: float = param(0.5, "a hold counts as a grasp once it lasted this long (a flick is none)")
    let_go_s: float = param(0.1, "a let-go counts once it lasted this long")
    contact_n: float = param(1.0, "a finger presses when its pad's force is at least this")
    grip_fingers: int = param(2, "a hold needs this many fingers pressing, unless the hand carries the object up")
    rest_s: float = param(0.3, "arat: at rest on the platform this long is a success")
    settle_s: float = param(1.0, "from the scene set to START: objects settle, the subject sees them")
    replace_s: float = param(1.0, "box_and_blocks: from the block put back to the next TRANSPORT")
    inter_trial_s: float = param(2.0, "TASK RETURN this long between trials (with marks: to set the scene)")
    wait_for_user_s: float = param(0.5, "a trial starts only while the user has sent a USER_COMMAND within "
                                        "this long (0: without waiting)")
    repeat_task_s: float = param(1.0, "the instruction in force is sent again this often, unchanged")
    max_aborts: int = param(3, "a trial the rig aborted this many times in a row ends the run")
    answer_timeout_s: float = param(2.0, "SIM_CONTROL unanswered this long is sent again")
    marks: bool = param(False, "hardware: score from stdin marks, no SIM_CONTROL (see the service docstring)")
    tick_hz: float = param(20.0, "rate of the trial's clock: start, time limit, marks")

    def __post_init__(self):
        if self.protocol not in PROTOCOLS:
            raise ParamError(f"{self.protocol!r} is not one of {', '.join(PROTOCOLS)}", "protocol")
        if self.mode not in MODES:
            raise ParamError(f"{self.mode!r} is not one of {', '.join(MODES)}", "mode")
        for name in ("trials", "time_limit_s", "repeat_task_s", "max_aborts"):
            if not getattr(self, name) > 0:
                raise ParamError(f"must be positive, not {getattr(self, name)}", name)
        for name in ("grasp_s", "let_go_s", "wait_for_user_s"):
            if not 0 <= getattr(self, name) < np.inf:
                raise ParamError(f"must be a duration >= 0, not {getattr(self, name)}", name)
        if self.protocol == "arat" and f"arat_{self.object}" not in scene_names():
            raise ParamError(f"no ARAT scene for {self.object!r} (objects: {', '.join(ARAT_OBJECTS)})", "object")
        if self.protocol == "multi_object" and self.object not in ("", *multi_object_blocks()):
            raise ParamError(f"multi_object names one of {', '.join(multi_object_blocks())} or '', "
                             f"not {self.object!r}", "object")


@dataclass(frozen=True)
class TrialRecord:
    trial_id: int
    object: str
    summary: TrialSummary


class Trials(Service):
    """The experimenter: ARAT, Box and Blocks and multi-object trials, scored from the truth (or marks)."""

    name = "trials"
    Params = TrialsParams
    inputs = (
        Input("SIM_TRUTH", "on_truth"),
        Input("HAND_STATE", "on_hand_state"),
        Input("ASSIST_STATUS", "on_assist_status"),
        Input("ARM_STATE", "on_arm_state"),
        Input("SIM_EVENT", "on_sim_event"),
        Input("USER_COMMAND", "on_user_command"),
    )
    outputs = ("SIM_CONTROL", "TASK", "TRIAL_EVENT")
    periodic = (Periodic("tick", hz="tick_hz"),)

    def start(self, now: int) -> None:
        p = self.params
        self.layout = Layout(carry_height_m=p.carry_height_m, separation_m=p.separation_m)
        self.trial_id, self.next_trial_id = -1, 0
        self.aborts = 0  # of the trial in hand, in a row
        self.arm_fault = ""  # the arm's safety_reason while it is faulted
        self.phase, self.until_us = "between", now  # the first tick starts the first trial
        self.plan: TrialPlan | None = None
        self.scorer: Scorer | None = None
        self.started_us = self.asked_us = 0
        self.unanswered = 0  # scene requests in a row that timed out
        self.pending: set[int] = set()
        self.next_request = 1
        self.fingers = 0
        self.user_heard_us: int | None = None
        self.task: msgs.task_t | None = None  # the instruction in force
        self.task_sent_us = now
        self.events: list[tuple[int, float, str]] = []  # this trial's (EVENT_*, elapsed_s, detail)
        self.records: list[TrialRecord] = []
        self.reader = LineReader() if p.marks else None
        self.scene_trouble = Trouble(self.ctx, "trials", "setting the scene", "scene set")
        self.label_trouble = Trouble(self.ctx, "trials", "mode label", "the assist's mode matches the label")
        self.ready_trouble = Trouble(self.ctx, "trials", "waiting to start", "ready to start")
        self.ctx.metrics.update(trial=-1, trials_done=0, trials_aborted=0, transfers=0)
        if p.marks:
            self.ctx.log.info("trials: %s", HELP)

    @property
    def done(self) -> bool:
        return self.phase == "done"

    # --- inputs ---------------------------------------------------------------------------------------

    def on_hand_state(self, msg: msgs.hand_state_t, now: int) -> None:
        self.fingers = fingers_touching(msg, self.params.contact_n)

    def on_user_command(self, msg: msgs.user_command_t, now: int) -> None:
        self.user_heard_us = now

    def on_assist_status(self, msg: msgs.assist_status_t, now: int) -> None:
        actual = "ait" if msg.mode == msgs.assist_status_t.MODE_AIT else "dc"
        self.label_trouble.report("" if actual == self.params.mode else
                                  f"the assist runs {actual}, the trials are labelled {self.params.mode}")

    def on_arm_state(self, msg: msgs.wam_state_t, now: int) -> None:
        self.arm_fault = msg.safety_reason if msg.safety in ARM_FAULTS else ""
        if self.arm_fault and self.phase in ("running", "replacing"):
            self._abort(f"arm faulted: {self.arm_fault}", now)

    def on_truth(self, msg: msgs.sim_truth_t, now: int) -> None:
        if self.phase != "running" or self.params.marks:
            return
        objects = {o.name: Seen(np.array(o.position), np.array(o.linear_velocity), o.touching_hand, o.touching_table)
                   for o in msg.objects}
        self._handle(self.scorer.update(self._elapsed(now), objects, self.fingers), now)
        if self.scorer.wants_reset and not self.scorer.ended:
            self.phase, self.until_us = "replacing", None
            self._instruct(T.ACTION_REST, now)
            self._place_block(now)

    def on_sim_event(self, msg: msgs.sim_event_t, now: int) -> None:
        if msg.request_id not in self.pending:
            return
        self.pending.discard(msg.request_id)
        if not msg.accepted:  # e.g. a place under the hand: try another
            self.scene_trouble.report(msg.reason)
            self.pending.clear()
            if self.phase == "setup":
                self._set_scene(now)
            elif self.phase == "replacing":
                self._place_block(now)
            return
        if not self.pending:
            self.unanswered = 0
            self.scene_trouble.report("")
            if self.phase == "setup":
                self.phase, self.until_us = "settle", now + round(self.params.settle_s * 1e6)
            elif self.phase == "replacing":
                self.scorer.placed()
                self.until_us = now + round(self.params.replace_s * 1e6)

    # --- the trial's clock ------------------------------------------------------------------------------

    def tick(self, now: int, dt: float) -> None:
        if self.reader is not None:
            self._take_marks(now)
        phase = self.phase
        if phase in ("running", "replacing"):
            self._handle(self.scorer.expire(self._elapsed(now)), now)
        if self.phase == "between" and now >= self.until_us:
            self._next_trial(now)
        elif self.phase == "setup" and now - self.asked_us > self.params.answer_timeout_s * 1e6:
            self.unanswered += 1
            if self.unanswered > 1:  # the first may have gone out before a starting emulator listened
                self.scene_trouble.report("the emulator does not answer SIM_CONTROL; asking again")
            self._set_scene(now)
        elif self.phase == "settle" and now >= self.until_us and self._ready(now):
            self._start(now)
        elif self.phase == "replacing" and self.until_us is not None and now >= self.until_us:
            self.phase = "running"
            self._instruct(self.plan.action, now)
        repeat_due = now - self.task_sent_us >= self.params.repeat_task_s * 1e6
        if repeat_due and self.task is not None and self.phase != "done":
            self._say(now)

    def _ready(self, now: int) -> bool:
        wait_us = self.params.wait_for_user_s * 1e6
        user_there = wait_us == 0 or (self.user_heard_us is not None and now - self.user_heard_us <= wait_us)
        why = (f"the arm is faulted ({self.arm_fault})" if self.arm_fault else
               "" if user_there else "no USER_COMMAND: the user is not there")
        self.ready_trouble.report(f"trial {self.trial_id}: {why}" if why else "")
        return not why

    def _next_trial(self, now: int) -> None:
        if self.next_trial_id >= self.params.trials:
            self.phase = "done"
            self._instruct(T.ACTION_REST, now)
            self.ctx.log.info("trials: all %d done", self.params.trials)
            return
        self.trial_id = self.next_trial_id
        self.ctx.metrics["trial"] = self.trial_id
        self._instruct(T.ACTION_REST, now)
        if self.params.marks:  # the experimenter set the scene by hand
            self.plan = plan_trial(self.params.protocol, self.params.object, self.layout, self.ctx.rng)
            self.phase, self.until_us = "settle", now
        else:
            self._set_scene(now)

    def _set_scene(self, now: int) -> None:
        """Loads the scene and puts the protocol's objects anew: a fresh plan for each attempt."""
        self.phase, self.asked_us = "setup", now
        self.plan = plan_trial(self.params.protocol, self.params.object, self.layout, self.ctx.rng)
        self.pending.clear()
        self._control(C.OP_RESET, now, scene=self.plan.scene)
        for placement in self.plan.spawns:
            self._control(C.OP_REMOVE, now, name=placement.name)
        for placement in self.plan.spawns:
            self._control(C.OP_SPAWN, now, placement)

    def _place_block(self, now: int) -> None:
        self._control(C.OP_PLACE, now, near_side(self.plan, self.layout, self.ctx.rng))

    def _start(self, now: int) -> None:
        p, plan = self.params, self.plan
        self.scorer = Scorer(Rules(
            goal=plan.goal, target=plan.target, rest_height_m=plan.rest_height_m, time_limit_s=p.time_limit_s,
            destination=plan.region, others=plan.others, reference_height_m=p.reference_height_m,
            grasp_s=p.grasp_s, let_go_s=p.let_go_s, grip_fingers=p.grip_fingers, settle_s=p.rest_s, reach_m=p.reach_m))
        self.phase, self.started_us, self.events = "running", now, []
        self._event(Event(E.EVENT_START, plan.target, plan.scene), now)
        self._instruct(plan.action, now)

    def _take_marks(self, now: int) -> None:
        for line in self.reader.lines():
            mark = mark_from_line(line)
            if mark is None or self.phase not in ("running", "replacing"):
                self.ctx.log.info("trials: %r is no mark now; %s", line.strip(), HELP)
                continue
            self._event(Event(E.EVENT_MARK, self.plan.target, line.strip()), now)
            self._handle(self.scorer.declared(mark.event, mark.note), now)

    # --- outputs ------------------------------------------------------------------------------------------

    def _handle(self, events: list[Event], now: int) -> None:
        for event in events:
            self._event(event, now)
            self.ctx.metrics["transfers"] = self.scorer.transfers
            if event.kind in TERMINAL:
                self._end(now)

    def _abort(self, reason: str, now: int) -> None:
        """The rig, not the subject, stopped the trial: it does not count, and runs again."""
        self._event(Event(E.EVENT_ABORTED, self.plan.target, reason), now)
        self.aborts += 1
        self.ctx.metrics["trials_aborted"] += 1
        self._instruct(T.ACTION_REST, now)
        self.pending.clear()
        if self.aborts >= self.params.max_aborts:
            self.phase = "done"
            why = f"trial {self.trial_id}: {self.aborts} aborted attempts in a row ({reason}): the run ends"
            self.ctx.log.error("trials: %s; the rig needs a person", why)
            self.ctx.set_state(msgs.heartbeat_t.STATE_DEGRADED, why)
            return
        self.ctx.log.warning("trials: trial %d aborted (%s): it runs again", self.trial_id, reason)
        self.phase, self.until_us = "between", now + round(self.params.inter_trial_s * 1e6)

    def _end(self, now: int) -> None:
        self.aborts, self.next_trial_id = 0, self.trial_id + 1
        summary = summarize(self.events)
        self.records.append(TrialRecord(self.trial_id, self.plan.target, summary))
        self.ctx.metrics["trials_done"] = len(self.records)
        self.ctx.log.info("trials: trial %d (%s, %s): %s after %.1f s, %d drops, %d transfers", self.trial_id,
                          self.plan.target, self.params.mode, EVENT_NAMES[summary.outcome], self.events[-1][1],
                          summary.drops, summary.transfers)
        self.phase, self.until_us = "between", now + round(self.params.inter_trial_s * 1e6)
        self.pending.clear()
        self._instruct(T.ACTION_RETURN, now)

    def _event(self, event: Event, now: int) -> None:
        elapsed = self._elapsed(now)
        self.events.append((event.kind, elapsed, event.detail))
        msg = msgs.trial_event_t()
        msg.utime, msg.trial_id, msg.protocol, msg.mode = now, self.trial_id, self.params.protocol, self.params.mode
        msg.event, msg.object, msg.elapsed_s, msg.detail = event.kind, event.object, elapsed, event.detail
        self.ctx.publish("TRIAL_EVENT", msg)

    def _instruct(self, action: int, now: int) -> None:
        msg = msgs.task_t()
        msg.utime, msg.trial_id, msg.action = now, max(self.trial_id, 0), action
        if action in (T.ACTION_TRANSPORT, T.ACTION_GRASP_LIFT):
            msg.object, msg.destination = self.plan.target, list(self.plan.destination_m)
            msg.lift_height = self.params.lift_height_m if action == T.ACTION_GRASP_LIFT else 0.0
        self.task = msg
        self._say(now)

    def _say(self, now: int) -> None:
        self.task_sent_us = now
        self.ctx.publish("TASK", self.task)

    def _control(self, op: int, now: int, placement: Placement | None = None, scene: str = "", name: str = "") -> None:
        msg = msgs.sim_control_t()
        msg.utime, msg.request_id, msg.op, msg.scene = now, self.next_request, op, scene
        msg.name = placement.name if placement else name
        msg.type = placement.type_name if placement and op == C.OP_SPAWN else ""
        msg.position = list(placement.position_m) if placement else [0.0, 0.0, 0.0]
        msg.orientation = list(placement.orientation) if placement else [0.0, 0.0, 0.0, 1.0]
        self.pending.add(self.next_request)
        self.next_request += 1
        self.ctx.publish("SIM_CONTROL", msg)

    def _elapsed(self, now: int) -> float:
        return max(0.0, (now - self.started_us) / 1e6)
