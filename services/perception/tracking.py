"""Objects followed across frames: stable ids, smoothed poses, and patience with what is hidden.

Each frame's detections are matched to the tracks by position, in two passes of Hungarian
assignment: first near where each track's constant-velocity Kalman filter predicts it, a track of
the detection's type before any other (recognition now and then takes one object for another of
its size: a track's type is the one its detections gave with the most summed score), then, for
what is left, near where a confirmed track of the detection's type was last seen, so that an object
moved while unseen (carried, pushed, placed) takes its id back instead of getting a new one. A new track is
confirmed, and reported, after ``confirm_hits`` matches. A track without a match is missed only
where the caller's ``visible`` says the camera would have seen it; missed for ``drop_after_s`` of
frame time it is dropped. One that could not be seen (hidden by the arm, out of the picture) is kept
as it was: an object that cannot be seen has not gone.

Pure: frame times and detections in, tracks out; nothing is read from a clock or a bus.
"""

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from filterpy.common import Q_discrete_white_noise
from filterpy.kalman import KalmanFilter
from scipy.optimize import linear_sum_assignment
from scipy.spatial.transform import Rotation

from ait.runtime.params import param
from services.perception.detection import Detection

POSITION_ROWS = slice(0, None, 2)  # the state is (x, vx, y, vy, z, vz): filterpy's order by dimension
START_SPEED_SIGMA_M_S = 0.1  # a new object stands still, give or take a push
OUT_OF_GATE = 1e9  # the cost of a pair outside the gate: assigned only when nothing else is left


@dataclass(frozen=True)
class TrackerParams:
    gate_m: float = param(0.05, "a detection this close to where a track is predicted can be its object "
                                "(objects of one size stand at least 10 cm apart)")
    reacquire_m: float = param(0.3, "a detection left unmatched this close to where a confirmed, unmatched track "
                                    "of its type was last seen takes that track's id (an object moved while unseen)")
    confirm_hits: int = param(3, "matches before a new track is confirmed and reported")
    drop_after_s: float = param(1.0, "a track missed for this long where the camera would have seen it is dropped")
    position_sigma_m: float = param(0.005, "standard deviation of a detection's position")
    acceleration_sigma_m_s2: float = param(0.5, "how fast an object's velocity may change (process noise)")
    orientation_gain: float = param(0.3, "the share of the way to each detection's orientation the estimate moves")
    orientation_reset_rad: float = param(0.5, "a detection's orientation this far from the estimate replaces it: "
                                              "smoothing across a jump (another fit of a symmetric object) "
                                              "would give a pose that fits neither")


@dataclass(frozen=True, eq=False)
class Track:
    """A confirmed object as the tracker reports it, world frame."""

    track_id: int
    type: str
    position_m: np.ndarray  # (3,) smoothed
    orientation_xyzw: np.ndarray  # (4,) smoothed, unit
    score: float  # of the latest detection
    last_seen_utime: int  # frame time of the latest detection


Visible = Callable[[np.ndarray], np.ndarray]  # positions (N, 3) -> (N,) bool: would the camera see them?


class Tracker:
    """Follows detections across frames; ``update`` once per usable frame, in time order."""

    def __init__(self, params: TrackerParams = TrackerParams()):
        self.params = params
        self._tracks: list[_Track] = []
        self._next_id = 0
        self._frame_utime: int | None = None

    def update(self, frame_utime: int, detections: Sequence[Detection], visible: Visible) -> list[Track]:
        """The confirmed tracks after the frame taken at ``frame_utime`` (us) with ``detections``."""
        p = self.params
        since_us = 0 if self._frame_utime is None else frame_utime - self._frame_utime
        self._frame_utime = frame_utime
        tracks, left = self._tracks, list(detections)

        pairs = _assign(tracks, left, lambda t: t.predicted_m(frame_utime), p.gate_m, any_type=True)
        for track, detection in pairs:
            track.update(detection, frame_utime, p)
        unmatched = _others(tracks, [t for t, _ in pairs])
        left = _others(left, [d for _, d in pairs])

        confirmed = [t for t in unmatched if t.track_id is not None]
        pairs = _assign(confirmed, left, lambda t: t.position_m, p.reacquire_m)
        for track, detection in pairs:
            track.restart(detection, frame_utime, p)
        unmatched = _others(unmatched, [t for t, _ in pairs])
        left = _others(left, [d for _, d in pairs])

        gone = set()
        if unmatched:
            seen = visible(np.array([t.position_m for t in unmatched]))
            for track, was_seen in zip(unmatched, seen):
                if was_seen:
                    track.missed_us += since_us
                    if track.track_id is None or track.missed_us >= round(p.drop_after_s * 1e6):
                        gone.add(id(track))
        self._tracks = [t for t in tracks if id(t) not in gone] + [_Track(d, frame_utime, p) for d in left]

        for track in self._tracks:
            if track.track_id is None and track.hits >= p.confirm_hits:
                track.track_id, self._next_id = self._next_id, self._next_id + 1
        return [t.report() for t in self._tracks if t.track_id is not None]


class _Track:
    def __init__(self, detection: Detection, utime: int, p: TrackerParams):
        self.type_scores: dict[str, float] = {}
        self.track_id: int | None = None
        self.hits = 0
        self.kf = KalmanFilter(dim_x=6, dim_z=3)
        self.kf.H = np.kron(np.eye(3), [[1.0, 0.0]])
        self.kf.R = np.eye(3) * p.position_sigma_m ** 2
        self.restart(detection, utime, p)

    @property
    def type(self) -> str:
        return max(self.type_scores, key=self.type_scores.get)

    @property
    def position_m(self) -> np.ndarray:
        return self.kf.x[POSITION_ROWS, 0]

    def predicted_m(self, utime: int) -> np.ndarray:
        return (_transition(utime - self.utime) @ self.kf.x)[POSITION_ROWS, 0]

    def restart(self, detection: Detection, utime: int, p: TrackerParams) -> None:
        """Starts the estimate afresh at the detection (a new object, or one found elsewhere)."""
        self.kf.x = np.zeros((6, 1))
        self.kf.x[POSITION_ROWS, 0] = detection.position_m
        self.kf.P = np.diag(np.tile([p.position_sigma_m ** 2, START_SPEED_SIGMA_M_S ** 2], 3))
        self.orientation = Rotation.from_quat(detection.orientation_xyzw)
        self._seen(detection, utime)

    def update(self, detection: Detection, utime: int, p: TrackerParams) -> None:
        dt_s = (utime - self.utime) / 1e6
        self.kf.predict(F=_transition(utime - self.utime),
                        Q=Q_discrete_white_noise(2, dt_s, p.acceleration_sigma_m_s2 ** 2, block_size=3))
        self.kf.update(np.asarray(detection.position_m, float))
        self.orientation = smoothed_orientation(self.orientation, Rotation.from_quat(detection.orientation_xyzw),
                                                p.orientation_gain, p.orientation_reset_rad)
        self._seen(detection, utime)

    def _seen(self, detection: Detection, utime: int) -> None:
        self.utime = self.last_seen_utime = utime
        self.score = float(detection.score)
        self.type_scores[detection.type] = self.type_scores.get(detection.type, 0.0) + self.score
        self.hits += 1
        self.missed_us = 0

    def report(self) -> Track:
        return Track(self.track_id, self.type, self.position_m.copy(), self.orientation.as_quat(),
                     self.score, self.last_seen_utime)


def smoothed_orientation(estimate: Rotation, measured: Rotation, gain: float, reset_rad: float) -> Rotation:
    """``gain`` of the way from ``estimate`` to ``measured`` along the shorter arc (q and -q are one
    rotation, and a yaw of pi is one of -pi), or ``measured`` itself when further than ``reset_rad``."""
    step = (estimate.inv() * measured).as_rotvec()  # scipy takes the shorter arc: |angle| <= pi
    if np.linalg.norm(step) > reset_rad:
        return measured
    return estimate * Rotation.from_rotvec(gain * step)


def _transition(dt_us: int) -> np.ndarray:
    return np.kron(np.eye(3), [[1.0, dt_us / 1e6], [0.0, 1.0]])


def _assign(tracks: list[_Track], detections: list[Detection], where: Callable[[_Track], np.ndarray],
            gate_m: float, any_type: bool = False) -> list[tuple[_Track, Detection]]:
    """The pairs of a track and a detection within ``gate_m`` of ``where(track)`` whose total
    distance is least (Hungarian), each track and detection in one pair at most; a pair of two types
    only with ``any_type``, and then costing ``gate_m`` more, so that any pair of one type wins."""
    if not tracks or not detections:
        return []
    distance = np.linalg.norm(np.array([where(t) for t in tracks])[:, None, :]
                              - np.array([d.position_m for d in detections])[None, :, :], axis=2)
    other_type = np.array([[t.type != d.type for d in detections] for t in tracks])
    feasible = (distance <= gate_m) & (any_type | ~other_type)
    rows, cols = linear_sum_assignment(np.where(feasible, distance + gate_m * other_type, OUT_OF_GATE))
    return [(tracks[r], detections[c]) for r, c in zip(rows, cols) if feasible[r, c]]


def _others(items: list, taken: list) -> list:
    """``items`` without those in ``taken`` (by identity), in order."""
    ids = {id(x) for x in taken}
    return [x for x in items if id(x) not in ids]
