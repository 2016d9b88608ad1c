"""Scoring a trial from its events and path, against values worked out by hand."""

import numpy as np
import pytest

from ait.study.records import TrialEvent, count_submovements, path_length_m, split_trials, trial_record

RATE_HZ = 50.0


def bell_reaches(durations_s: list[float], pause_s: float, distance_m: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-jerk reaches along x, one after another with a still pause between them: each one
    speed peak (15/8 of its mean speed at mid-reach)."""
    t, x, clock, here = [0.0], [0.0], 0.0, 0.0
    for duration in durations_s:
        for tau in np.arange(1, round(duration * RATE_HZ) + 1) / (duration * RATE_HZ):
            t.append(clock + tau * duration)
            x.append(here + distance_m * (10 * tau**3 - 15 * tau**4 + 6 * tau**5))
        clock, here = clock + duration, here + distance_m
        for _ in range(round(pause_s * RATE_HZ)):
            clock += 1 / RATE_HZ
            t.append(clock)
            x.append(here)
    position = np.zeros((len(t), 3))
    position[:, 0] = x
    return np.array(t), position


def test_path_length_of_an_l_shaped_path():
    path = np.array([[0, 0, 0], [0.3, 0, 0], [0.3, 0.4, 0]], dtype=float)
    assert path_length_m(path) == pytest.approx(0.7)
    assert path_length_m(path[:1]) == 0.0


def test_three_reaches_with_pauses_are_three_submovements():
    t, position = bell_reaches([1.0, 0.8, 1.2], pause_s=0.5)
    assert count_submovements(t, position) == 3
    assert path_length_m(position) == pytest.approx(0.3, abs=1e-9)


def test_one_smooth_reach_is_one_submovement_and_stillness_none():
    t, position = bell_reaches([1.5], pause_s=0.5)
    assert count_submovements(t, position) == 1
    assert count_submovements(t, np.zeros_like(position)) == 0


def test_jitter_below_the_thresholds_is_not_a_submovement():
    t, position = bell_reaches([1.0], pause_s=2.0)
    rng = np.random.default_rng(0)
    jittered = position + rng.normal(0.0, 1e-5, position.shape)  # 10 um of sensor noise: < 1 mm/s smoothed
    assert count_submovements(t, jittered) == 1


def events(*items) -> list[TrialEvent]:
    """(event, elapsed_s) pairs of one trial started at utime 1e6."""
    return [TrialEvent(1_000_000 + round(elapsed * 1e6), name, elapsed) for name, elapsed in items]


def test_a_successful_trial_with_a_drop_and_a_regrasp():
    trial = events(("START", 0.0), ("GRASP", 4.3), ("LIFT", 5.0), ("DROP", 6.1), ("GRASP", 7.5),
                   ("RELEASE", 9.0), ("SUCCESS", 9.4))
    record = trial_record(trial, np.array([0.0, 1.0]), np.array([[0, 0, 0], [0.1, 0, 0]]), mode="ait", trial=0)
    assert record["mode"] == "ait" and record["trial"] == 0
    assert (record["outcome"], record["success"], record["completion_s"], record["first_grasp_s"]) == \
        ("SUCCESS", True, 9.4, 4.3)
    assert (record["drops"], record["transfers"], record["path_length_m"]) == (1, 0, 0.1)


def test_a_timed_out_trial_has_no_completion_and_box_and_blocks_counts_transfers():
    trial = events(("START", 0.0), ("GRASP", 3.0), ("TRANSFER", 10.0), ("GRASP", 15.0), ("TRANSFER", 30.0),
                   ("TIMEOUT", 120.0))
    record = trial_record(trial, np.zeros(0), np.zeros((0, 3)))
    assert (record["success"], record["completion_s"], record["duration_s"]) == (False, None, 120.0)
    assert (record["transfers"], record["first_grasp_s"], record["submovements"]) == (2, 3.0, 0)


def test_a_trial_the_study_stopped_waiting_for_is_unfinished():
    record = trial_record(events(("START", 0.0), ("GRASP", 2.0)), np.zeros(0), np.zeros((0, 3)))
    assert (record["outcome"], record["success"], record["duration_s"]) == ("UNFINISHED", False, 2.0)


def test_split_trials_drops_events_before_a_start_and_after_an_ending():
    stream = [TrialEvent(0, "GRASP", 0.0), *events(("START", 0.0), ("FAILURE", 5.0)),
              TrialEvent(7_000_000, "DROP", 6.0), *events(("START", 0.0), ("SUCCESS", 3.0))]
    trials = split_trials(stream)
    assert [[e.event for e in trial] for trial in trials] == [["START", "FAILURE"], ["START", "SUCCESS"]]


def test_split_trials_drops_an_attempt_the_rig_aborted_and_keeps_its_rerun():
    stream = [*events(("START", 0.0), ("GRASP", 2.0), ("ABORTED", 3.0)), *events(("START", 0.0), ("SUCCESS", 4.0)),
              *events(("START", 0.0), ("ABORTED", 1.0))]
    assert [[e.event for e in trial] for trial in split_trials(stream)] == [["START", "SUCCESS"]]
