"""What a study keeps from the bus: the experimenter's events, the arm's path, the instructions and
where the objects were, taken from the same channels in lockstep (a tap) and in real time (LCM).

Nothing here publishes; the trials are split and scored afterwards (:mod:`.records`).
"""

from dataclasses import dataclass

import numpy as np

from ait import msgs
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose
from ait.study.records import ENDINGS, TrialEvent, event_from_message, split_trials, window

CHANNELS = ("TRIAL_EVENT", "WAM_STATE", "TASK", "SIM_TRUTH")
CHANNEL_REGEX = "|".join(CHANNELS)
WAM_STRIDE = 10  # of WAM_STATE's 500 Hz, 50 Hz is plenty for a path and its speed peaks


@dataclass(frozen=True)
class Trial:
    """One trial's events and the end effector's path during it (world frame, s since START)."""

    events: list[TrialEvent]
    t_s: np.ndarray  # (T,)
    position_m: np.ndarray  # (T, 3), grasp frame origin
    object_start_m: np.ndarray | None  # where the trial's object stood at START (simulation only)
    destination_m: np.ndarray | None  # the latest instruction's destination by the trial's end, if any


class Recorder:
    """``on_message(channel, data, now)`` for every payload on CHANNELS."""

    def __init__(self):
        self.events: list[TrialEvent] = []
        self.ended = 0
        self._wam_count = 0
        self._wam_utime: list[int] = []
        self._wam_q: list[tuple[float, ...]] = []
        self._destinations: list[tuple[int, np.ndarray]] = []
        self._truth: msgs.sim_truth_t | None = None
        self._starts: dict[int, np.ndarray] = {}  # START utime -> object position

    def on_message(self, channel: str, data: bytes, now: int) -> None:
        if channel == "WAM_STATE":
            self._wam_count += 1
            if self._wam_count % WAM_STRIDE == 1:
                state = msgs.wam_state_t.decode(data)
                self._wam_utime.append(state.utime)
                self._wam_q.append(state.position)
        elif channel == "TRIAL_EVENT":
            event = event_from_message(msgs.trial_event_t.decode(data))
            self.events.append(event)
            self.ended += event.event in ENDINGS
            if event.event == "START" and self._truth is not None:
                self._note_start(event)
        elif channel == "SIM_TRUTH":
            self._truth = msgs.sim_truth_t.decode(data)
        elif channel == "TASK":
            task = msgs.task_t.decode(data)
            if task.action in (msgs.task_t.ACTION_TRANSPORT, msgs.task_t.ACTION_REACH):
                self._destinations.append((task.utime, np.array(task.destination)))

    def trials(self) -> list[Trial]:
        """Every trial so far, its path through the forward kinematics of the grasp frame."""
        description = load_description()
        utime = np.array(self._wam_utime, dtype=np.int64)
        result = []
        for events in split_trials(self.events):
            start, end = events[0].utime, events[-1].utime
            inside = window(utime, start, end)
            q = np.array(self._wam_q)[inside] if inside.any() else np.zeros((0, 7))
            position_m = np.array([grasp_pose(description, qi)[:3, 3] for qi in q]).reshape(-1, 3)
            destination = next((d for t, d in reversed(self._destinations) if t <= end), None)
            result.append(Trial(events, (utime[inside] - start) / 1e6, position_m, self._starts.get(start),
                                destination))
        return result

    def _note_start(self, event: TrialEvent) -> None:
        for obj in self._truth.objects:
            if obj.name == event.object:
                self._starts[event.utime] = np.array(obj.position)
