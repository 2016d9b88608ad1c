"""Where a preshaped hand's fingers are, in the grasp frame: what the assistance keeps clear of the
fixtures when it offers a grasp. A pinch's preshape spans about 29 cm, and offered beside the
release platform it pressed a finger on the platform instead of closing on the cube.
"""

import functools

import numpy as np

from ait.robot.description import RobotDescription
from ait.robot.links import (
    FINGER_LINKS,
    GRASP_LINK,
    INNER_JOINTS,
    OUTER_JOINTS,
    PALM_LINK,
    SPREAD_JOINTS,
    link_transforms,
    robot_links,
)

POINTS_PER_LINK = 4  # from the joint to the link's far end: a link across a fixture's edge is caught


def preshape_points(desc: RobotDescription, inner_rad: tuple[float, float, float], spread_rad: float) -> np.ndarray:
    """(3 fingers x 2 links x POINTS_PER_LINK, 3) points on the fingers' centre lines, grasp frame,
    the inner links at ``inner_rad`` (F1, F2, F3) and the outer ones where the coupling takes them
    when the finger closes on nothing."""
    hand = desc.hand
    angles = {joint: spread_rad for joint in SPREAD_JOINTS}
    for inner_joint, outer_joint, angle in zip(INNER_JOINTS, OUTER_JOINTS, inner_rad):
        angles[inner_joint] = angle
        angles[outer_joint] = angle * hand.outer_per_inner
    links, palm2grasp = _hand_links(desc)
    poses = link_transforms(links, PALM_LINK, angles)
    geometry = hand.finger
    along = np.linspace(0.0, 1.0, POINTS_PER_LINK)
    points = []
    for inner_link, outer_link in FINGER_LINKS:
        for link, length in ((inner_link, geometry.inner_length_m), (outer_link, geometry.outer_length_m)):
            pose = palm2grasp @ poses[link]
            points.append(pose[:3, 3] + np.outer(along * length, pose[:3, 2]))  # links run along their z
    return np.concatenate(points)


@functools.cache
def _hand_links(desc: RobotDescription):
    links = robot_links(desc)
    return links, np.linalg.inv(link_transforms(links, PALM_LINK)[GRASP_LINK])
