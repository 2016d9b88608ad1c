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

Joint angles come by joint name (``ait.robot.links``): J1..J7 from ARM_STATE, the fingers from
HAND_STATE; :func:`robot_joint_angles` assembles them.
"""

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ait.robot.description import Box, Cylinder, RobotDescription
from ait.robot.links import ARM_JOINTS, INNER_JOINTS, OUTER_JOINTS, SPREAD_JOINTS, Link, robot_links


def robot_joint_angles(arm_rad: Sequence[float], spread_rad: float, inner_rad: Sequence[float],
                       outer_rad: Sequence[float]) -> dict[str, float]:
    """Every movable joint's angle by name, from the arm's and the hand's readings (F1 and F2 share
    the spread)."""
    names = (*ARM_JOINTS, *SPREAD_JOINTS, *INNER_JOINTS, *OUTER_JOINTS)
    angles = (*arm_rad, spread_rad, spread_rad, *inner_rad, *outer_rad)
    return dict(zip(names, map(float, angles), strict=True))


class RobotFilter:
    """Tells the robot's points from the rest, for one robot description.

    What does not change between frames is worked out once: every shape's size grown by the margin,
    and its place in its link, so that a frame's test is one product of the points with every
    shape's axes (the axial one of a cylinder last) and a comparison with the grown sizes. The last
    joint angles' link poses are kept (the arm stands still as often as not).
    """

    def __init__(self, desc: RobotDescription, margin_m: float = 0.025):
        self.links: tuple[Link, ...] = robot_links(desc)
        self.margin_m = margin_m
        self._movable = tuple(link.joint.name for link in self.links if link.joint and link.joint.axis is not None)
        self._poses: tuple[tuple[float, ...], dict[str, np.ndarray]] | None = None
        boxes = [(i, shape) for i, link in enumerate(self.links) for shape in link.shapes if isinstance(shape, Box)]
        cylinders = [(i, shape) for i, link in enumerate(self.links) for shape in link.shapes
                     if isinstance(shape, Cylinder)]
        others = [shape for link in self.links for shape in link.shapes if not isinstance(shape, Box | Cylinder)]
        if others:
            raise TypeError(f"no inside test for a {type(others[0]).__name__}")
        # per shape: its link, its axes' order in the link (a cylinder's axial one last), its centre
        self._shape_link = np.array([i for i, _ in boxes + cylinders], int)
        self._shape_axes = np.array([(0, 1, 2) for _ in boxes]
                                    + [_AXES_AXIAL_LAST[shape.axis] for _, shape in cylinders], int).reshape(-1, 3)
        self._shape_centre = np.array([shape.center_m for _, shape in boxes + cylinders], float).reshape(-1, 3)
        self._boxes = len(boxes)
        self._box_half = np.array([np.multiply(shape.size_m, 0.5) + margin_m for _, shape in boxes]).reshape(-1, 3)
        self._cylinder_half = np.array([shape.length_m / 2 + margin_m for _, shape in cylinders])
        self._cylinder_radius_sq = np.array([(shape.radius_m + margin_m) ** 2 for _, shape in cylinders])

    def link2world(self, joint_rad: Mapping[str, float]) -> dict[str, np.ndarray]:
        """Each link's pose (4, 4) at the given joint angles (the base is the world frame); read-only,
        kept for the same angles."""
        missing = [name for name in self._movable if name not in joint_rad]
        if missing:
            raise KeyError(f"no angle for joint {missing[0]!r}; give every movable joint (robot_joint_angles)")
        angles = tuple(float(joint_rad[name]) for name in self._movable)
        if self._poses is not None and self._poses[0] == angles:
            return self._poses[1]
        poses = {}
        for link in self.links:
            if link.joint is None:
                pose = np.eye(4)
            else:
                pose = poses[link.joint.parent] @ link.joint.origin
                if link.joint.axis is not None:
                    pose[:3, :3] = pose[:3, :3] @ _rotation_about(link.joint.axis, joint_rad[link.joint.name])
            pose.setflags(write=False)
            poses[link.name] = pose
        self._poses = (angles, poses)
        return poses

    def robot_points(self, points_m: np.ndarray, joint_rad: Mapping[str, float]) -> np.ndarray:
        """Boolean mask (N,) of the world points within the margin of the robot's shapes."""
        poses = self.link2world(joint_rad)
        link2world = np.array([poses[link.name] for link in self.links])[self._shape_link]  # (S, 4, 4)
        # shape s's axes in the world, as columns in the order of _shape_axes: (S, 3, 3)
        axes = np.take_along_axis(link2world[:, :3, :3], self._shape_axes[:, None, :], axis=2)
        # a point p in shape s's frame (its axes reordered) is p @ axes[s] - offset[s]
        offset = np.einsum("si,sij->sj", link2world[:, :3, 3], axes) + np.take_along_axis(
            self._shape_centre, self._shape_axes, axis=1)
        # (S, 3, N): each shape's coordinates of every point, each coordinate contiguous over the points;
        # einsum, not a matrix product: OpenBLAS would share this one between threads whose spinning
        # afterwards costs more CPU than the product itself
        columns = np.ascontiguousarray(axes.transpose(0, 2, 1).reshape(-1, 3))  # (3 S, 3)
        in_shapes = (np.einsum("ak,kn->an", columns, np.ascontiguousarray(np.asarray(points_m, float).T))
                     .reshape(len(axes), 3, -1) - offset[:, :, None])
        b = self._boxes
        boxes = np.abs(in_shapes[:b]) <= self._box_half[:, :, None]
        inside = (boxes[:, 0] & boxes[:, 1] & boxes[:, 2]).any(axis=0)
        cylinders = in_shapes[b:]
        radial_sq = cylinders[:, 0] ** 2 + cylinders[:, 1] ** 2
        inside |= ((np.abs(cylinders[:, 2]) <= self._cylinder_half[:, None])
                   & (radial_sq <= self._cylinder_radius_sq[:, None])).any(axis=0)
        return inside


_AXES_AXIAL_LAST = {"x": (1, 2, 0), "y": (2, 0, 1), "z": (0, 1, 2)}


def _rotation_about(axis: Sequence[float], angle_rad: float) -> np.ndarray:
    """The rotation (3, 3) by ``angle_rad`` about the unit ``axis`` (Rodrigues' formula)."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle_rad) * k + (1.0 - math.cos(angle_rad)) * (k @ k)
