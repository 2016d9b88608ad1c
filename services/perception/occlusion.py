"""Would the camera have seen an object where a track has it, or does something hide it?

A track without a detection is missed only if its object could have been seen: its position is in
front of the camera and inside the picture, and the depth image around it reaches it. A reading
nearer than the object by more than ``in_front_m`` (more than the object's own size, whose near
side is what the camera sees) is something in front of it, the arm or a hand; no reading at all
(shadow, out of range) tells nothing, and counts as hidden. What the robot holds or reaches is
hidden by the robot's own filter (the service's part).
"""

import numpy as np

from ait.services.perception.cloud import DepthFrame

WINDOW_PX = 2  # the median over 5 x 5 pixels: one noisy or missing reading does not decide


def seen_in(frame: DepthFrame, positions_m: np.ndarray, in_front_m: float) -> np.ndarray:
    """(N,) bool: which world points (N, 3) the frame shows, not hidden and not outside the picture."""
    world2camera = np.linalg.inv(frame.camera2world)
    in_camera = positions_m @ world2camera[:3, :3].T + world2camera[:3, 3]
    k, (height, width) = frame.intrinsics, frame.depth_m.shape
    z = in_camera[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        cols = np.round(k.fx * in_camera[:, 0] / z + k.cx)
        rows = np.round(k.fy * in_camera[:, 1] / z + k.cy)
    in_picture = (z > 0) & (cols >= 0) & (cols < width) & (rows >= 0) & (rows < height)
    seen = np.zeros(len(positions_m), bool)
    for i in np.flatnonzero(in_picture):
        row, col = int(rows[i]), int(cols[i])
        window = frame.depth_m[max(row - WINDOW_PX, 0):row + WINDOW_PX + 1, max(col - WINDOW_PX, 0):col + WINDOW_PX + 1]
        readings = window[window > 0]
        seen[i] = readings.size > 0 and np.median(readings) >= z[i] - in_front_m
    return seen
