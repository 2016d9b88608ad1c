"""Fixtures a grasp's preshaped fingers must clear. A grasp whose fingers would meet one costs as
much as one the arm cannot reach (c_kin infinite) and is not offered: offered beside the release
platform, a pinch pressed a finger on the platform's top instead of closing on the cube.

The assistance knows one fixture: the release platform under the release area, the column below
the area's floor (it is the platform's top) across the area's footprint.
"""

import numpy as np

Box = tuple[np.ndarray, np.ndarray]  # (lower, upper) corners, world frame


def fixtures_below(release_area_m) -> tuple[Box, ...]:
    """The release area's platform as a box (none without a release area)."""
    if release_area_m is None:
        return ()
    lower, upper = np.asarray(release_area_m[0], dtype=float), np.asarray(release_area_m[1], dtype=float)
    return ((np.array([lower[0], lower[1], -np.inf]), np.array([upper[0], upper[1], lower[2]])),)


def fingers_clear(points_m: np.ndarray, grasp2world: np.ndarray, fixtures: tuple[Box, ...],
                  clearance_m: float) -> bool:
    """No finger point (grasp frame) comes within ``clearance_m`` of a fixture with the grasp frame
    at ``grasp2world`` (4, 4)."""
    world = points_m @ grasp2world[:3, :3].T + grasp2world[:3, 3]
    return not any(np.any(np.all((world >= lower - clearance_m) & (world <= upper + clearance_m), axis=1))
                   for lower, upper in fixtures)
