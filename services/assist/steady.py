"""Steadier object positions for the grasp targets: each track's reports averaged while it stays put.

Perception reports each object anew every frame, with a few millimetres of noise per axis (5 mm in
the stand-in), and the grasp pose the assistance steers to jumped by as much at every frame. A
small cube's pinch holds from about 1 cm off its pose, and the hand closed up to 2 cm off.
Averaging the last ``window`` reports of a still object takes the noise down by the root of their
number; a report farther than ``moved_m`` from the mean starts the average again, so an object that
is picked up, dropped or pushed is followed at once.
"""

from collections import deque
from dataclasses import replace

import numpy as np

from services.assist.autonomy import SeenObject


class SteadyObjects:
    def __init__(self, window: int, moved_m: float):
        self.window, self.moved_m = window, moved_m
        self._reports: dict[int, deque] = {}  # track id -> its last positions since it last moved

    def update(self, objects: list[SeenObject]) -> list[SeenObject]:
        """The objects of one report, each at the mean of its recent positions."""
        steady = []
        for obj in objects:
            reports = self._reports.get(obj.track_id)
            if reports is None or np.linalg.norm(obj.position_m - np.mean(reports, axis=0)) > self.moved_m:
                reports = self._reports[obj.track_id] = deque(maxlen=self.window)
            reports.append(obj.position_m)
            steady.append(replace(obj, position_m=np.mean(reports, axis=0)))
        seen = {obj.track_id for obj in objects}
        self._reports = {track: reports for track, reports in self._reports.items() if track in seen}
        return steady
