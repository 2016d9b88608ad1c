"""Tracking against hand-computed values: ids, confirmation, Kalman smoothing, gating and the
Hungarian assignment, types by vote, reacquisition, misses only where the camera could see,
orientation wrap-around."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from services.perception.detection import Detection
from services.perception.tracking import Tracker, TrackerParams, smoothed_orientation

FRAME_US = 100_000  # 10 Hz
START_US = 1_000_000
IDENTITY_XYZW = np.array([0.0, 0.0, 0.0, 1.0])


def everywhere(positions):
    return np.ones(len(positions), bool)


def nowhere(positions):
    return np.zeros(len(positions), bool)


def cube(x: float, y: float = 0.0, yaw_rad: float = 0.0, type_name: str = "cube_75mm", score: float = 0.9) -> Detection:
    return Detection(type_name, np.array([x, y, 0.0375]), Rotation.from_euler("z", yaw_rad).as_quat(), score)


def run(tracker: Tracker, frames, visible=everywhere, start_us: int = START_US):
    """Feeds one list of detections per frame at 10 Hz; the tracks after each frame."""
    return [tracker.update(start_us + i * FRAME_US, detections, visible) for i, detections in enumerate(frames)]


def test_a_new_object_is_reported_after_confirm_hits_frames_and_keeps_its_id():
    tracker = Tracker(TrackerParams(confirm_hits=3))
    history = run(tracker, [[cube(0.5)]] * 20)
    assert history[0] == [] and history[1] == []
    assert all([t.track_id for t in tracks] == [0] for tracks in history[2:])
    track = history[-1][0]
    assert track.type == "cube_75mm"
    assert track.position_m == pytest.approx([0.5, 0.0, 0.0375])
    assert track.score == 0.9
    assert track.last_seen_utime == START_US + 19 * FRAME_US


def test_the_position_follows_the_constant_velocity_kalman_filter():
    # sigma 1 cm (R = 1e-4 m^2), start speed sigma 0.1 m/s, no process noise, dt = 0.1 s:
    # P- = [[1e-4 + 0.1^2 * 0.01, 0.1 * 0.01], [0.1 * 0.01, 0.01]] = [[2e-4, 1e-3], [1e-3, 1e-2]]
    # K = P- H^T / (2e-4 + 1e-4) = (2/3, 10/3): a detection 3 cm on puts the position at 2 cm and
    # the velocity at 0.1 m/s, and the next prediction 1 cm further
    tracker = Tracker(TrackerParams(confirm_hits=1, position_sigma_m=0.01, acceleration_sigma_m_s2=0.0))
    _, [second] = run(tracker, [[cube(0.5)], [cube(0.53)]])
    assert second.position_m[0] == pytest.approx(0.52)
    assert second.position_m[1:] == pytest.approx([0.0, 0.0375])
    [internal] = tracker._tracks
    assert internal.predicted_m(START_US + 2 * FRAME_US)[0] == pytest.approx(0.53)


def test_assignment_minimises_the_total_distance_within_the_gate():
    # tracks at 0 and 5 cm, detections at 3 and 8 cm: the nearest pair (5 -> 3, 2 cm) would leave
    # the track at 0 with nothing within its 5 cm gate; the least total distance pairs 0 -> 3, 5 -> 8
    tracker = Tracker(TrackerParams(confirm_hits=1, gate_m=0.05))
    start = run(tracker, [[cube(0.0), cube(0.05)]] * 3)[-1]
    ids = {round(t.position_m[0], 3): t.track_id for t in start}
    after = tracker.update(START_US + 3 * FRAME_US, [cube(0.03), cube(0.08)], everywhere)
    assert len(after) == 2
    moved = {t.track_id: t.position_m[0] for t in after}
    assert moved[ids[0.0]] < moved[ids[0.05]], "each track took the detection on its own side"
    assert moved[ids[0.0]] == pytest.approx(0.03, abs=0.01)


def test_a_track_takes_the_type_its_detections_gave_with_the_most_summed_score():
    tracker = Tracker(TrackerParams(confirm_hits=1))
    ball = cube(0.5, type_name="ball_75mm")
    history = run(tracker, [[cube(0.5)]] * 3 + [[ball]] * 2)  # cube 2.7, ball 1.8
    assert [(t.track_id, t.type) for t in history[-1]] == [(0, "cube_75mm")]
    history = run(tracker, [[ball]] * 2, start_us=START_US + 5 * FRAME_US)  # ball 3.6
    assert [(t.track_id, t.type) for t in history[-1]] == [(0, "ball_75mm")]


def test_within_the_gate_a_detection_of_the_tracks_type_wins_over_a_nearer_one_of_another():
    tracker = Tracker(TrackerParams(confirm_hits=1, gate_m=0.05))
    run(tracker, [[cube(0.5)]] * 3)
    after = tracker.update(START_US + 3 * FRAME_US, [cube(0.5, type_name="ball_75mm"), cube(0.52)], everywhere)
    assert [(t.track_id, t.type) for t in after] == [(0, "cube_75mm"), (1, "ball_75mm")]
    assert after[0].position_m[0] > 0.5


def test_a_track_missed_where_it_would_be_seen_is_dropped_after_drop_after_s_of_frame_time():
    tracker = Tracker(TrackerParams(confirm_hits=1, drop_after_s=0.3))
    *_, last_hit = run(tracker, [[cube(0.5)]] * 3)
    missed = run(tracker, [[]] * 3, start_us=START_US + 3 * FRAME_US)
    assert [len(tracks) for tracks in missed] == [1, 1, 0], "0.1 and 0.2 s missed: kept; 0.3 s: dropped"
    assert missed[1][0].last_seen_utime == last_hit[0].last_seen_utime == START_US + 2 * FRAME_US
    assert missed[1][0].position_m == pytest.approx(last_hit[0].position_m)
    [new] = tracker.update(START_US + 6 * FRAME_US, [cube(0.5)], everywhere)
    assert new.track_id == 1, "ids are not reused"


def test_a_hidden_track_is_kept_without_a_miss_however_long_and_found_again():
    tracker = Tracker(TrackerParams(confirm_hits=1, drop_after_s=0.3))
    run(tracker, [[cube(0.5)]] * 3)
    t = START_US + 3 * FRAME_US
    missed = run(tracker, [[]] * 2, start_us=t)  # 0.2 s missed in view
    hidden = run(tracker, [[]] * 50, nowhere, start_us=t + 2 * FRAME_US)  # 5 s behind the arm
    assert all([track.track_id for track in tracks] == [0] for tracks in missed + hidden)
    [again] = tracker.update(t + 52 * FRAME_US, [cube(0.5)], everywhere)
    assert again.track_id == 0
    in_view_again = run(tracker, [[]] * 3, start_us=t + 53 * FRAME_US)
    assert [len(tracks) for tracks in in_view_again] == [1, 1, 0], "the found track's misses start afresh"


def test_a_tentative_track_missed_in_view_is_dropped_at_once_and_kept_when_hidden():
    tracker = Tracker(TrackerParams(confirm_hits=3))
    run(tracker, [[cube(0.5)], []])
    assert tracker._tracks == []
    run(tracker, [[cube(0.5)], [], [cube(0.5)], [cube(0.5)]], lambda p: np.zeros(len(p), bool),
        start_us=START_US + 2 * FRAME_US)
    [track] = tracker.update(START_US + 6 * FRAME_US, [cube(0.5)], everywhere)
    assert track.track_id == 0, "three hits, the hidden frame between them no miss"


def test_an_object_moved_while_unseen_takes_its_id_back_within_reacquire_m():
    tracker = Tracker(TrackerParams(confirm_hits=2, gate_m=0.05, reacquire_m=0.3))
    run(tracker, [[cube(0.5, 0.1)]] * 3)
    [moved] = tracker.update(START_US + 3 * FRAME_US, [cube(0.5, -0.1, yaw_rad=1.0)], everywhere)
    assert moved.track_id == 0
    assert moved.position_m == pytest.approx([0.5, -0.1, 0.0375]), "restarted where it was found, not smoothed"
    assert Rotation.from_quat(moved.orientation_xyzw).as_euler("xyz")[2] == pytest.approx(1.0)
    far = tracker.update(START_US + 4 * FRAME_US, [cube(0.5, 0.3)], everywhere)
    assert [t.track_id for t in far] == [0], "40 cm away: a new tentative track; the old one missed once"


def test_orientation_moves_the_gain_of_the_way_along_the_shorter_arc():
    near_pi, past_pi = Rotation.from_euler("z", np.pi - 0.01), Rotation.from_euler("z", -np.pi + 0.01)
    halfway = smoothed_orientation(near_pi, past_pi, gain=0.5, reset_rad=0.5)
    assert halfway.magnitude() == pytest.approx(np.pi), "yaw pi, not 0"
    flipped = Rotation.from_quat(-near_pi.as_quat())  # the same rotation, the other sign
    assert smoothed_orientation(near_pi, flipped, 0.5, 0.5).approx_equal(near_pi)
    quarter = Rotation.from_euler("z", np.pi / 2)
    assert smoothed_orientation(Rotation.identity(), quarter, 0.5, reset_rad=0.5).approx_equal(quarter), \
        "a jump beyond reset_rad is taken whole"


def test_the_tracker_smooths_yaw_across_plus_minus_pi():
    tracker = Tracker(TrackerParams(confirm_hits=1, orientation_gain=0.5))
    run(tracker, [[cube(0.5, yaw_rad=np.pi - 0.01)]])
    [track] = tracker.update(START_US + FRAME_US, [cube(0.5, yaw_rad=-np.pi + 0.01)], everywhere)
    assert abs(Rotation.from_quat(track.orientation_xyzw).as_euler("xyz")[2]) == pytest.approx(np.pi)
    assert np.linalg.norm(track.orientation_xyzw) == pytest.approx(1.0)
