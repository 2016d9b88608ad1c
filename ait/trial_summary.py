"""What one trial's events add up to, as the paper's tables count it: shared by the experimenter,
which reports it when a trial ends, and by studies, which record it."""

from dataclasses import dataclass

from ait import msgs

E = msgs.trial_event_t
TERMINAL = (E.EVENT_SUCCESS, E.EVENT_FAILURE, E.EVENT_TIMEOUT)


@dataclass(frozen=True)
class TrialSummary:
    """A trial's score from its events, as the paper's tables count it."""

    outcome: int  # the terminal event (EVENT_SUCCESS, EVENT_FAILURE, EVENT_TIMEOUT), -1 while running
    completion_s: float | None  # elapsed at SUCCESS
    first_grasp_s: float | None  # elapsed at the first GRASP
    drops: int
    transfers: int
    detail: str  # the terminal event's


def summarize(events: list[tuple[int, float, str]]) -> TrialSummary:
    """``events``: (EVENT_*, elapsed_s, detail) of one trial, in order."""
    kinds = [kind for kind, _, _ in events]
    terminal = next(((kind, t, detail) for kind, t, detail in events if kind in TERMINAL), (-1, None, ""))
    grasps = [t for kind, t, _ in events if kind == E.EVENT_GRASP]
    return TrialSummary(outcome=terminal[0], completion_s=terminal[1] if terminal[0] == E.EVENT_SUCCESS else None,
                        first_grasp_s=grasps[0] if grasps else None, drops=kinds.count(E.EVENT_DROP),
                        transfers=kinds.count(E.EVENT_TRANSFER), detail=terminal[2])
