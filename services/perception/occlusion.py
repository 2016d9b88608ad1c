"""Would the camera have seen an object where a track has it, or does something hide it?

A track without a detection is missed only if its object could have been seen whole: the part of
the picture it would fill (a square of ``radius_m`` about its position) lies inside the picture,
mostly has readings, and nearly all of them reach it. A reading nearer than the object by more than
``in_front_m`` (more than the object's own size, whose near side is what the camera sees) is
something in front of it, the arm or a hand; a missing reading (shadow, out of range) tells nothing.
A partly hidden object is hidden: recognition may well not know it from what is left. What the
robot holds or reaches is hidden by the robot's own filter (the service's part).
"""

import numpy as np

from services.perception.cloud import DepthFrame

SEEN_FRACTION = 0.9  # of the readings about an object that must reach it for it to be seen whole
READ_FRACTION = 0.5  # of the pixels about an object that must have a reading for the frame to tell


def seen_in(frame: DepthFrame, positions_m: np.ndarray, in_front_m: float, radius_m: float) -> np.ndarray:
    """(N,) bool: which world points (N, 3), each with an object of ``radius_m`` about it, the frame
    shows whole, not hidden and not cut by the picture's edge."""
    world2camera = np.linalg.inv(frame.camera2world)
    in_camera = positions_m @ world2camera[:3, :3].T + world2camera[:3, 3]
    k, (height, width) = frame.intrinsics, frame.depth_m.shape
    z = in_camera[:, 2]
    seen = np.zeros(len(positions_m), bool)
    for i in np.flatnonzero(z > 0):
        col, row = k.fx * in_camera[i, 0] / z[i] + k.cx, k.fy * in_camera[i, 1] / z[i] + k.cy
        half = max(1, round(k.fx * radius_m / z[i]))
        left, top, right, bottom = round(col) - half, round(row) - half, round(col) + half + 1, round(row) + half + 1
        if left < 0 or top < 0 or right > width or bottom > height:
            continue
        window = frame.depth_m[top:bottom, left:right]
        readings = window[window > 0]
        seen[i] = (readings.size >= READ_FRACTION * window.size
                   and np.mean(readings >= z[i] - in_front_m) >= SEEN_FRACTION)
    return seen
