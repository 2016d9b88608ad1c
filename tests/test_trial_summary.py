from ait import msgs
from ait.trial_summary import summarize

E = msgs.trial_event_t


def test_a_trial_scores_its_first_grasp_drops_transfers_and_ending():
    events = [(E.EVENT_START, 0.0, ""), (E.EVENT_GRASP, 3.5, ""), (E.EVENT_DROP, 5.0, ""),
              (E.EVENT_GRASP, 7.25, ""), (E.EVENT_TRANSFER, 9.0, ""), (E.EVENT_SUCCESS, 12.0, "on the platform")]
    summary = summarize(events)
    assert (summary.outcome, summary.completion_s, summary.first_grasp_s) == (E.EVENT_SUCCESS, 12.0, 3.5)
    assert (summary.drops, summary.transfers, summary.detail) == (1, 1, "on the platform")


def test_a_trial_without_success_has_no_completion_time():
    assert summarize([(E.EVENT_START, 0.0, ""), (E.EVENT_TIMEOUT, 120.0, "")]).completion_s is None
    running = summarize([(E.EVENT_START, 0.0, "")])
    assert (running.outcome, running.first_grasp_s) == (-1, None)
