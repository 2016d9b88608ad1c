"""What happened in a trial, judged from the scene's truth: a small state machine, no I/O.

The experimenter watches the object the trial is about (and, in the multi-object task, the ones it
is not about). An object is *held* while it touches the hand, is off the table and either the
fingers press (the hand's pads, :func:`ait.robot.grip.fingers_touching`) or the hand carries it up
above ``reference_height_m``, standing on nothing (a small cube inside fully closed fingers presses
no pad); it *left the hand* once it no longer touches it. A let-go counts once it lasted
``let_go_s``, so a contact that flickers for a sample is no drop; a grasp once the hold lasted
``grasp_s``, as an experimenter watching would call it: an object flicked up by closing fingers and
out again at once was never grasped (nor dropped). Leaving the hand over the destination is a
release, anywhere else a drop (within reach it may be grasped again; out of reach the trial fails,
or in Box and Blocks the block is put back).
The goals:

- ``place`` (ARAT): the object comes to rest on the platform: SUCCESS;
- ``transfer`` (Box and Blocks): the block, carried over the partition, lands on the far side:
  TRANSFER, and the experimenter puts it back (:attr:`Scorer.wants_reset`); only the time ends it;
- ``lift`` (multi-object): the named block held above the reference height: SUCCESS; another
  block held: FAILURE.
"""

from dataclasses import dataclass, field

import numpy as np

from ait import msgs
from ait.trial_summary import TERMINAL

E = msgs.trial_event_t
GOALS = ("place", "transfer", "lift")
EVENT_NAMES = {getattr(E, name): name.removeprefix("EVENT_").lower() for name in dir(E) if name.startswith("EVENT_")}


@dataclass(frozen=True)
class Region:
    """Where the destination is: a platform's top (``place``), or the far side of a partition
    (``transfer``: y below ``far_y_m``, the partition's top at ``top_z_m``)."""

    lower_xy_m: tuple[float, float] = (-np.inf, -np.inf)
    upper_xy_m: tuple[float, float] = (np.inf, np.inf)
    top_z_m: float = 0.0  # the platform's top, or the partition's
    far_y_m: float = np.inf  # transfer: y below this is the far side

    def over(self, position_m: np.ndarray) -> bool:
        """The point is above the region (or beyond the partition)."""
        x, y = position_m[0], position_m[1]
        inside = self.lower_xy_m[0] <= x <= self.upper_xy_m[0] and self.lower_xy_m[1] <= y <= self.upper_xy_m[1]
        return bool(inside and y < self.far_y_m)


@dataclass(frozen=True)
class Rules:
    """How a trial is judged. Heights in m above the table top; the object's bottom is its
    position less ``rest_height_m`` (the object frame's height when it stands on a surface)."""

    goal: str  # one of GOALS
    target: str  # instance name of the object the trial is about
    rest_height_m: float
    time_limit_s: float
    destination: Region = Region()
    others: tuple[str, ...] = ()  # lift: holding one of these fails the trial
    table_z_m: float = 0.0
    reference_height_m: float = 0.05  # LIFT: the held object's bottom this high
    grasp_s: float = 0.5  # a hold lasts this long to count as a grasp
    let_go_s: float = 0.1  # and a let-go this long to count as one
    grip_fingers: int = 2  # fingers pressing for a hold
    rest_speed_m_s: float = 0.02  # slower than this, the object is at rest
    settle_s: float = 0.3  # at rest this long on the platform: placed
    on_surface_m: float = 0.01  # bottom this close to the platform's top: standing on it
    reach_m: float = 0.95  # horizontal distance from the robot's base beyond which an object is out of reach
    fallen_m: float = 0.05  # this far below the table top: fell off it


@dataclass(frozen=True)
class Seen:
    """One object in one SIM_TRUTH snapshot."""

    position_m: np.ndarray  # (3,) world
    velocity_m_s: np.ndarray  # (3,) world
    touching_hand: bool
    touching_table: bool


@dataclass(frozen=True)
class Event:
    kind: int  # trial_event_t.EVENT_*
    object: str
    detail: str = ""


@dataclass
class _Hold:
    """Debounced holding of one object: ``held`` flips when the opposite lasted long enough."""

    held: bool = False
    since_s: float | None = None  # when the opposite of ``held`` began

    def update(self, t: float, holding_now: bool, grasp_s: float, let_go_s: float) -> bool:
        """True when ``held`` flipped at this sample: a hold after ``grasp_s``, a let-go after ``let_go_s``."""
        if holding_now == self.held:
            self.since_s = None
            return False
        if self.since_s is None:
            self.since_s = t
        if t - self.since_s >= (let_go_s if self.held else grasp_s):
            self.held, self.since_s = holding_now, None
            return True
        return False


@dataclass
class Scorer:
    """Feed it every snapshot with :meth:`update`; it returns the events of that moment."""

    rules: Rules
    ended: bool = False
    transfers: int = 0
    wants_reset: bool = False  # transfer: the block is to be put back on the near side
    _holds: dict[str, _Hold] = field(default_factory=dict)
    _lifted: bool = False  # LIFT given for this hold
    _carried_over: bool = False  # transfer: held across the partition, above its top
    _released: bool = False  # left the hand over the destination
    _rest_since_s: float | None = None
    _last_far: bool | None = None

    def placed(self) -> None:
        """The experimenter put the object back: judge it afresh (the count stays)."""
        self.wants_reset = self._lifted = self._carried_over = self._released = False
        self._rest_since_s = self._last_far = None
        self._holds.pop(self.rules.target, None)

    def update(self, t: float, objects: dict[str, Seen], fingers_pressing: int) -> list[Event]:
        """``t``: s since the start; ``objects`` by instance name; ``fingers_pressing``: the hand's
        fingers whose pads press on something."""
        expired = self.expire(t)
        if expired or self.ended or self.wants_reset:
            return expired
        events = self._others(t, objects, fingers_pressing)
        if events:
            return events
        seen = objects.get(self.rules.target)
        return [] if seen is None else self._target(t, seen, fingers_pressing)

    def expire(self, t: float) -> list[Event]:
        """TIMEOUT once ``t`` reaches the time limit (in Box and Blocks, the end of every trial)."""
        if self.ended or t < self.rules.time_limit_s:
            return []
        detail = f"{self.transfers} transfers" if self.rules.goal == "transfer" else ""
        return self._end(Event(E.EVENT_TIMEOUT, self.rules.target, detail))

    def declared(self, kind: int, detail: str) -> list[Event]:
        """An event the experimenter declares without the truth (a keyboard mark, a faulted arm): a
        terminal one ends the trial."""
        if self.ended:
            return []
        self.transfers += kind == E.EVENT_TRANSFER
        event = Event(kind, self.rules.target, detail)
        return self._end(event) if kind in TERMINAL else [event]

    # --- internals ----------------------------------------------------------------------------------

    def _end(self, event: Event) -> list[Event]:
        self.ended = True
        return [event]

    def _holding(self, t: float, name: str, seen: Seen, fingers_pressing: int) -> tuple[bool, bool]:
        """(held, changed at this sample) of the named object."""
        r = self.rules
        bottom_m = self._bottom_m(seen)
        carried = bottom_m >= r.reference_height_m and not self._on_destination(seen, bottom_m)
        now = seen.touching_hand and not seen.touching_table and (fingers_pressing >= r.grip_fingers or carried)
        hold = self._holds.setdefault(name, _Hold())
        # once held it stays held until it leaves the hand (set on the platform, it touches no table)
        changed = hold.update(t, seen.touching_hand if hold.held else now, r.grasp_s, r.let_go_s)
        return hold.held, changed

    def _others(self, t: float, objects: dict[str, Seen], fingers_pressing: int) -> list[Event]:
        for name in self.rules.others:
            seen = objects.get(name)
            if seen is not None and self._holding(t, name, seen, fingers_pressing) == (True, True):
                return self._end(Event(E.EVENT_FAILURE, name, f"grasped {name}, not {self.rules.target}"))
        return []

    def _target(self, t: float, seen: Seen, fingers_pressing: int) -> list[Event]:
        r, name = self.rules, self.rules.target
        held, changed = self._holding(t, name, seen, fingers_pressing)
        bottom_m = self._bottom_m(seen)
        events: list[Event] = []
        if changed and held:
            self._lifted = self._released = False
            events.append(Event(E.EVENT_GRASP, name))
        elif changed:
            self._released = r.goal != "lift" and r.destination.over(seen.position_m) and (
                r.goal == "place" or self._carried_over)
            events.append(Event(E.EVENT_RELEASE if self._released else E.EVENT_DROP, name))
        if held and not self._lifted and bottom_m >= r.reference_height_m:
            self._lifted = True
            events.append(Event(E.EVENT_LIFT, name))
            if r.goal == "lift":
                return events + self._end(Event(E.EVENT_SUCCESS, name))
        far = r.destination.over(seen.position_m)
        if r.goal == "transfer" and held and far and self._last_far is False:
            self._carried_over = bottom_m >= r.destination.top_z_m - r.on_surface_m
        self._last_far = far
        if not held:
            events += self._loose(t, seen, bottom_m)
        return events

    def _loose(self, t: float, seen: Seen, bottom_m: float) -> list[Event]:
        """The object is not in the hand: placed, transferred, fallen off the platform, or out of reach."""
        r, name = self.rules, self.rules.target
        out_of_reach = (np.hypot(*seen.position_m[:2]) > r.reach_m or bottom_m < -r.fallen_m)
        if r.goal == "transfer":
            if self._released and seen.touching_table and not r.destination.over(seen.position_m):
                self._released = False  # bounced back off the partition: on the near side after all
            elif self._released and seen.touching_table:
                self.transfers += 1
                self.wants_reset = True
                return [Event(E.EVENT_TRANSFER, name, f"transfer {self.transfers}")]
            if out_of_reach or (seen.touching_table and r.destination.over(seen.position_m)):
                self.wants_reset = True  # fell off the table, or got there around the partition
            return []
        if out_of_reach:
            return self._end(Event(E.EVENT_FAILURE, name, "out of reach"))
        if r.goal != "place" or not self._released:
            return []
        if seen.touching_table:
            self._released = False
            return [Event(E.EVENT_DROP, name, "fell off the destination")]
        moving = np.linalg.norm(seen.velocity_m_s) > r.rest_speed_m_s
        if not self._on_destination(seen, bottom_m) or moving or seen.touching_hand:
            self._rest_since_s = None
            return []
        self._rest_since_s = t if self._rest_since_s is None else self._rest_since_s
        if t - self._rest_since_s >= r.settle_s:
            return self._end(Event(E.EVENT_SUCCESS, name))
        return []


    def _bottom_m(self, seen: Seen) -> float:
        """The object's bottom above the table top."""
        return float(seen.position_m[2] - self.rules.rest_height_m - self.rules.table_z_m)

    def _on_destination(self, seen: Seen, bottom_m: float) -> bool:
        """Standing on the platform's top (``place``)."""
        r = self.rules
        return r.destination.over(seen.position_m) and abs(bottom_m - r.destination.top_z_m) < r.on_surface_m
