"""Per-trial records from what the experimenter reported (TRIAL_EVENT) and what the arm did.

Plain functions of plain data, so the scoring can be checked against hand-computed values and reused
for a lockstep study and a real-time one alike.

A simulated subject cannot rate difficulty as the paper's subjects did; the effort it spent stands
in for it: the end-effector's path length and its corrective sub-movements (peaks of the smoothed
speed profile, the classic measure of how often a reach had to be corrected).
"""

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from ait import msgs
from ait.trial_summary import summarize

EVENT_NAMES = {getattr(msgs.trial_event_t, name): name.removeprefix("EVENT_")
               for name in dir(msgs.trial_event_t) if name.startswith("EVENT_")}
KINDS = {name: kind for kind, name in EVENT_NAMES.items()}
ENDINGS = ("SUCCESS", "FAILURE", "TIMEOUT")
ABORTED = "ABORTED"  # the rig stopped the attempt; the trial runs again
UNFINISHED = "UNFINISHED"  # the study stopped waiting before the experimenter ended the trial
EFFORT_NOTE = ("difficulty proxy: a simulated subject cannot rate difficulty; path_length_m (end-effector "
               "path, m) and submovements (corrective sub-movements: peaks of the smoothed speed) report "
               "its effort instead")


@dataclass(frozen=True)
class TrialEvent:
    """One TRIAL_EVENT as plain data."""

    utime: int
    event: str  # START, GRASP, ..., as in trial_event_t without the EVENT_ prefix
    elapsed_s: float
    object: str = ""
    detail: str = ""


def event_from_message(msg: msgs.trial_event_t) -> TrialEvent:
    return TrialEvent(msg.utime, EVENT_NAMES.get(msg.event, f"UNKNOWN_{msg.event}"), msg.elapsed_s, msg.object,
                      msg.detail)


def split_trials(events: list[TrialEvent]) -> list[list[TrialEvent]]:
    """The events of each trial, START first and the ending last; events before the first START are
    dropped, and a trial still open at the end comes last without its ending. An attempt the rig
    aborted is no trial (the experimenter runs it again): it is dropped too."""
    trials: list[list[TrialEvent]] = []
    for event in events:
        if event.event == "START":
            trials.append([event])
        elif trials and trials[-1][-1].event not in ENDINGS:
            trials[-1].append(event)
            if event.event == ABORTED:
                trials.pop()
    return trials


def path_length_m(position_m: np.ndarray) -> float:
    """Length of a (T, 3) path."""
    return float(np.sum(np.linalg.norm(np.diff(position_m, axis=0), axis=1))) if len(position_m) > 1 else 0.0


def speed_profile(t_s: np.ndarray, position_m: np.ndarray, smooth_s: float = 0.2) -> np.ndarray:
    """Speed (T-1,) m/s between samples, smoothed by a centred moving average ``smooth_s`` wide (the
    decoder's bin jitter would otherwise count as sub-movements)."""
    speed = np.linalg.norm(np.diff(position_m, axis=0), axis=1) / np.diff(t_s)
    width = max(1, round(smooth_s / float(np.median(np.diff(t_s)))))
    if width == 1 or len(speed) < width:
        return speed
    return np.convolve(np.pad(speed, (width // 2, width - 1 - width // 2), mode="edge"), np.ones(width) / width,
                       mode="valid")


def count_submovements(t_s: np.ndarray, position_m: np.ndarray, *, smooth_s: float = 0.2,
                       min_peak_m_s: float = 0.01, min_prominence_m_s: float = 0.005) -> int:
    """Sub-movements: peaks of the smoothed speed at least ``min_peak_m_s`` fast that stand
    ``min_prominence_m_s`` above the dips beside them (a pause, or a slowing before a correction)."""
    if len(t_s) < 3:
        return 0
    peaks, _ = find_peaks(speed_profile(np.asarray(t_s), np.asarray(position_m), smooth_s),
                          height=min_peak_m_s, prominence=min_prominence_m_s)
    return len(peaks)


def trial_record(events: list[TrialEvent], t_s: np.ndarray, position_m: np.ndarray, **identity) -> dict:
    """One trial's record: ``identity`` (protocol, subject, mode, object, trial, seed) first, then the
    score from its events (the experimenter's own summary of them) and the effort from its
    end-effector path (samples within the trial)."""
    start, last = events[0], events[-1]
    summary = summarize([(KINDS[e.event], e.elapsed_s, e.detail) for e in events if e.event in KINDS])
    outcome = EVENT_NAMES[summary.outcome] if summary.outcome in EVENT_NAMES else UNFINISHED
    return {
        **identity,
        "outcome": outcome,
        "success": outcome == "SUCCESS",
        "completion_s": summary.completion_s,
        "duration_s": last.elapsed_s if outcome != UNFINISHED else (last.utime - start.utime) / 1e6,
        "first_grasp_s": summary.first_grasp_s,
        "drops": summary.drops,
        "transfers": summary.transfers,
        "path_length_m": round(path_length_m(position_m), 4),
        "submovements": count_submovements(t_s, position_m),
        "detail": last.detail,
    }


def window(utime: np.ndarray, start_utime: int, end_utime: int) -> np.ndarray:
    """Mask of the samples within [start, end]."""
    return (utime >= start_utime) & (utime <= end_utime)
