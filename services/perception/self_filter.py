"""The robot's own points, found from its joint angles and its description, to be left out.

Geometric, not rendered: each link's primitive shapes (the ones the URDF is written from, so they
match what the camera sees) are posed by forward kinematics and grown by a margin, and the points
inside any of them are the robot's. Rendering a robot-only mask would cost a PyBullet render per
frame (about 35 ms at 320x240, FACTS.md) and a tolerance in pixels, whose size in metres changes
with the distance to the camera; here the cost grows with the points above the table (a few
thousand) and the tolerance is in metres. The margin covers joint errors: 1 deg at every joint
moves the hand's shapes by up to 3.3 cm in the worst combination of signs, less in most; with the
2.5 cm margin, what such errors leave of the robot is slivers below segment's minimum cluster size
(measured with the worst signs, neutral pose and hand at a cube).

Joint angles come by joint name (``ait.robot.links``): J1..J7 from WAM_STATE, the fingers from
HAND_STATE; :func:`robot_joint_angles` assembles them.
"""

from collections.abc import Mapping, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from ait.robot.description import Box, Cylinder, RobotDescription, Shape
from ait.robot.links import ARM_JOINTS, INNER_JOINTS, OUTER_JOINTS, SPREAD_JOINTS, Link, robot_links

AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


def robot_joint_angles(arm_rad: Sequence[float], spread_rad: float, inner_rad: Sequence[float],
                       outer_rad: Sequence[float]) -> dict[str, float]:
    """Every movable joint's angle by name, from the arm's and the hand's readings (F1 and F2 share
    the spread)."""
    names = (*ARM_JOINTS, *SPREAD_JOINTS, *INNER_JOINTS, *OUTER_JOINTS)
    angles = (*arm_rad, spread_rad, spread_rad, *inner_rad, *outer_rad)
    return dict(zip(names, map(float, angles), strict=True))


class RobotFilter:
    """Tells the robot's points from the rest, for one robot description."""

    def __init__(self, desc: RobotDescription, margin_m: float = 0.025):
        self.links: tuple[Link, ...] = robot_links(desc)
        self.margin_m = margin_m

    def link2world(self, joint_rad: Mapping[str, float]) -> dict[str, np.ndarray]:
        """Each link's pose (4, 4) at the given joint angles (the base is the world frame)."""
        poses = {}
        for link in self.links:
            if link.joint is None:
                poses[link.name] = np.eye(4)
                continue
            pose = poses[link.joint.parent] @ link.joint.origin
            if link.joint.axis is not None:
                if link.joint.name not in joint_rad:
                    raise KeyError(f"no angle for joint {link.joint.name!r}; give every movable joint "
                                   f"(robot_joint_angles)")
                turn = np.eye(4)
                rotvec = np.multiply(link.joint.axis, joint_rad[link.joint.name])
                turn[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
                pose = pose @ turn
            poses[link.name] = pose
        return poses

    def robot_points(self, points_m: np.ndarray, joint_rad: Mapping[str, float]) -> np.ndarray:
        """Boolean mask (N,) of the world points within the margin of the robot's shapes."""
        inside = np.zeros(len(points_m), bool)
        poses = self.link2world(joint_rad)
        for link in self.links:
            link2world = poses[link.name]
            in_link = (points_m - link2world[:3, 3]) @ link2world[:3, :3]
            for shape in link.shapes:
                inside |= _inside(shape, in_link - shape.center_m, self.margin_m)
        return inside


def _inside(shape: Shape, in_shape: np.ndarray, margin_m: float) -> np.ndarray:
    """Points (shape frame: centred on the shape, axes of its link) within ``margin_m`` of it."""
    if isinstance(shape, Box):
        return np.all(np.abs(in_shape) <= np.multiply(shape.size_m, 0.5) + margin_m, axis=1)
    if isinstance(shape, Cylinder):
        axial = in_shape[:, AXIS_INDEX[shape.axis]]
        radial_sq = np.einsum("ij,ij->i", in_shape, in_shape) - axial ** 2
        return (np.abs(axial) <= shape.length_m / 2 + margin_m) & (radial_sq <= (shape.radius_m + margin_m) ** 2)
    raise TypeError(f"no inside test for a {type(shape).__name__}")
