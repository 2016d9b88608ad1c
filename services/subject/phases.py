"""The phases a subject goes through to do what the experimenter asked, judged on what it sees.

A small explicit state machine: each instruction starts in a phase and moves on when the (delayed)
view says the phase is done: the hand is at the object, the fingers are round it, the object is up,
over its destination, let go. It also moves back when the view says it went wrong, as a person
would: hand pushed off the object or closed on nothing, reach again; the object fell, reach for it
again (a quick re-grasp after a drop within reach, as the paper saw). The goals of each phase are
where the hand should be and how closed it should be; the control law turns them into velocities.
"""

from dataclasses import dataclass, field, replace
from enum import Enum, IntEnum

import numpy as np


class Action(IntEnum):
    """The experimenter's instruction (task_t.ACTION_*)."""

    REST = 0
    WATCH = 1
    REACH = 2
    GRASP_LIFT = 3
    TRANSPORT = 4
    RETURN = 5


class Phase(Enum):
    REST = "rest"  # no intended movement
    WATCH = "watch"  # imagine the movement the arm makes by itself
    REACH = "reach"  # hand to the goal, hand open
    GRASP = "grasp"  # close the hand, keeping it on the object
    LIFT = "lift"  # raise the object
    TRANSPORT = "transport"  # carry it over its destination
    RELEASE = "release"  # open the hand
    RETURN = "return"  # hand back to the rest position
    HOLD = "hold"  # done: keep the hand where the task left it


@dataclass(frozen=True)
class Task:
    action: Action
    object: str = ""  # the object's name in the scene
    # REACH: the hand's goal; TRANSPORT: the object's
    destination_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    lift_height_m: float = 0.0  # GRASP_LIFT: how far to raise the object


@dataclass(frozen=True)
class Seen:
    """The scene as the subject saw it a visual delay ago."""

    hand_m: np.ndarray  # (3,) grasp-frame position, world
    aperture: float  # 0 open .. 1 closed (see hand_aperture)
    objects: dict[str, "SeenObject"]
    still_s: float = 0.0  # how long the hand has stayed put (sight.Stillness)


@dataclass(frozen=True)
class SeenObject:
    position_m: np.ndarray  # (3,) object frame origin, world
    touching_hand: bool
    aim_height_m: float = 0.0  # the hand goes this far above the origin to hold it (from the top)

    @property
    def aim_m(self) -> np.ndarray:
        """Where the subject puts the hand to hold the object: a person reaches for the part of an
        object the fingers close on, not for its centre."""
        return self.position_m + np.array([0.0, 0.0, self.aim_height_m])


@dataclass(frozen=True)
class Plan:
    """How the subject goes about the tasks: when it takes a phase as done or failed, how high it
    carries, where it rests. Distances in m, apertures 0 open .. 1 closed."""

    rest_m: tuple[float, float, float]  # RETURN: where the hand goes (the neutral pose's grasp frame)
    at_object_m: float = 0.03  # close enough to start closing the hand
    off_object_m: float = 0.06  # the hand drifted this far while closing: open and reach again
    # a hand that stays put this long, nearer the object than off_object_m, is as near as it will
    # get (held there by the assistance, or stopped by the table): close it. Misjudging its depth, the
    # subject saw a hand held at a pinch's grasp pose as not yet at the object and never closed it
    stayed_s: float = 1.0
    arrived_m: float = 0.03  # at a lift height or over a destination
    dropped_m: float = 0.08  # the object this far from the hand and not touching it: it fell
    open_aperture: float = 0.15  # the hand counts as open below this (let go of an object)
    # at the object, closing starts from a hand less closed than this: an open hand, or one the
    # assistance preshaped (a third closed at most); waiting for it to look fully open, the subject
    # never closed a preshaped hand
    ready_aperture: float = 0.3
    holding_aperture: float = 0.3  # fingers round the object: touching it and closed past this
    missed_aperture: float = 0.9  # closed this far without touching: it missed
    # TRANSPORT: the object lifted straight up until it is this high above its destination (at least
    # by this), carried across level, and let go this high over it: up, over and down, as people set
    # an object on a raised surface, rather than a diagonal that drags it into the surface's side
    carry_clearance_m: float = 0.05
    # carrying: the goal aperture is this much more closed than the hand, a light steady squeeze. A person
    # holding an object intends to keep holding it, not to close the hand as hard as it goes; through a
    # noisy decoder, that weak intention sometimes reads as "open" (the paper's unintended releases).
    holding_squeeze: float = 0.05


@dataclass(frozen=True)
class State:
    phase: Phase
    lift_from_m: np.ndarray | None = None  # where the hand was when the grasp closed


@dataclass(frozen=True)
class Goal:
    """Where the hand should go (None: no translation intended) and how closed it should be (None:
    no grasp intended)."""

    position_m: np.ndarray | None
    aperture: float | None


FIRST_PHASE = {Action.REST: Phase.REST, Action.WATCH: Phase.WATCH, Action.REACH: Phase.REACH,
               Action.GRASP_LIFT: Phase.REACH, Action.TRANSPORT: Phase.REACH, Action.RETURN: Phase.RETURN}
_CARRYING = (Phase.LIFT, Phase.TRANSPORT, Phase.HOLD)  # with the object in the hand


def hand_aperture(inner_rad, inner_max_rad: float) -> float:
    """How closed the hand looks, 0 open .. 1 closed: the mean inner angle of its two most closed
    fingers over their range. A pinch leaves the thumb open; it looks closed when F1 and F2 are."""
    return float(np.mean(sorted(inner_rad)[1:])) / inner_max_rad


def first_state(task: Task) -> State:
    return State(FIRST_PHASE[task.action])


def next_state(state: State, task: Task, seen: Seen, plan: Plan) -> State:
    """The phase after this bin's view; only the grasping tasks have more than one."""
    if task.action not in (Action.GRASP_LIFT, Action.TRANSPORT):
        return state
    target = seen.objects.get(task.object)
    if target is None:
        return state
    phase, hand = state.phase, seen.hand_m
    to_object_m = float(np.linalg.norm(target.aim_m - hand))
    if phase in _CARRYING and not target.touching_hand and to_object_m > plan.dropped_m:
        return State(Phase.REACH)
    if phase == Phase.REACH:
        near = to_object_m < plan.at_object_m or to_object_m < plan.off_object_m and seen.still_s >= plan.stayed_s
        ready = near and seen.aperture < plan.ready_aperture
        return State(Phase.GRASP) if ready else state
    if phase == Phase.GRASP:
        if target.touching_hand and seen.aperture >= plan.holding_aperture:
            return State(Phase.LIFT, lift_from_m=hand.copy())
        missed = seen.aperture >= plan.missed_aperture and not target.touching_hand
        return State(Phase.REACH) if missed or to_object_m > plan.off_object_m else state
    goal = goal_of(state, task, seen, plan).position_m
    arrived = goal is not None and np.linalg.norm(goal - hand) < plan.arrived_m
    if phase == Phase.LIFT and arrived:
        return replace(state, phase=Phase.TRANSPORT if task.action == Action.TRANSPORT else Phase.HOLD)
    if phase == Phase.TRANSPORT and arrived:
        return replace(state, phase=Phase.RELEASE)
    if phase == Phase.RELEASE and seen.aperture < plan.open_aperture:
        return State(Phase.RETURN)
    return state


def goal_of(state: State, task: Task, seen: Seen, plan: Plan) -> Goal:
    """The hand's goal in this phase."""
    phase = state.phase
    if phase in (Phase.REST, Phase.WATCH):
        return Goal(None, None)
    if phase == Phase.RETURN:
        return Goal(np.array(plan.rest_m), 0.0)
    if task.action == Action.REACH:
        return Goal(task.destination_m, 0.0)
    target = seen.objects.get(task.object)
    if phase in (Phase.REACH, Phase.GRASP):
        if target is None:  # not in view: stay and wait for it
            return Goal(seen.hand_m, 0.0)
        return Goal(target.aim_m, 0.0 if phase == Phase.REACH else 1.0)
    holding = min(seen.aperture + plan.holding_squeeze, 1.0)
    if task.action == Action.GRASP_LIFT and phase in (Phase.LIFT, Phase.HOLD):
        return Goal(state.lift_from_m + np.array([0.0, 0.0, task.lift_height_m]), holding)
    # where the hand goes to hold the object, as it hangs in the hand, clear above its destination
    in_hand_m = seen.hand_m - target.position_m if target is not None else np.zeros(3)
    over_m = task.destination_m + in_hand_m + np.array([0.0, 0.0, plan.carry_clearance_m])
    if phase == Phase.LIFT:
        rise = max(plan.carry_clearance_m, over_m[2] - state.lift_from_m[2])
        return Goal(state.lift_from_m + np.array([0.0, 0.0, rise]), holding)
    if phase == Phase.TRANSPORT:
        return Goal(over_m, holding)
    # RELEASE: open where the hand is
    return Goal(None, 0.0)
