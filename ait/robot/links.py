"""The robot as a tree of rigid links and joints, built from the description.

The one place where the DH table, the F/T sensor, the hand mount and the fingers become joint
origins, shapes and inertials: the URDF is written from it and the kinematic model takes the mass
carried by the flange from it, so the two cannot disagree.

Arm: a URDF joint turns its child about the child's own origin, so each link frame must lie on its
joint's axis. Link i's frame is therefore DH frame i moved by -a_i along its x, axes unchanged: the
DH frame itself wherever a_i = 0, that is everywhere except links 3 and 4 (a = +-0.045 m). The
flange (link 7) and everything after it are exact.

Tool: the ``ft_sensor`` frame is at the sensor's centre, half its thickness above the flange, axes
of the flange frame; its centre of mass is there too, because PyBullet reports a joint's reaction
wrench about the child link's centre of mass. The hand frame (``bh_palm``) is on the sensor's tool
face turned by ``mount_yaw_rad`` about z, with z out of the palm and y toward F3; ``grasp_frame`` is
the hand frame moved ``grasp_height_m`` along z. Each finger: a knuckle on the palm (turned by the spread
joint for F1 and F2, fixed for the thumb F3) with x from the spread axis to the inner joint and z
along the palm normal; the inner and outer links have z along the finger, and close (positive
angles) about -y, toward the palm centre; at zero the fingers lie flat in the palm's plane, as
Barrett's kinematics has them (the 0..140 deg range then ends with the fingers over the palm). The outer link's fixed
pre-bend is in its joint origin, so its angle counts from the pre-bent pose.
"""

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ait.robot.description import Box, Cylinder, FingerGeometry, JointLimits, RobotDescription, Shape
from ait.robot.inertia import Inertial, combined, shapes_inertial, transformed
from ait.robot.transforms import rotation_about, rotation_x, rotation_y, rotation_z, translation

BASE_LINK = "wam_base"
ARM_LINKS = tuple(f"wam_link{i}" for i in range(1, 8))
ARM_JOINTS = tuple(f"wam_j{i}" for i in range(1, 8))
FLANGE_LINK = ARM_LINKS[-1]
FT_SENSOR_LINK = "ft_sensor"
FT_JOINT = "ft_sensor_joint"
PALM_LINK = "bh_palm"
GRASP_LINK = "grasp_frame"
SPREAD_JOINTS = ("bh_spread_1", "bh_spread_2")  # F1, F2: the emulator drives them as one motor
INNER_JOINTS = ("bh_f1_inner", "bh_f2_inner", "bh_f3_inner")
OUTER_JOINTS = ("bh_f1_outer", "bh_f2_outer", "bh_f3_outer")
HAND_JOINTS = (*SPREAD_JOINTS, *(joint for pair in zip(INNER_JOINTS, OUTER_JOINTS) for joint in pair))
FINGER_LINKS = tuple((f"bh_f{n}_inner_link", f"bh_f{n}_outer_link") for n in (1, 2, 3))

_CLOSING_AXIS = (0.0, -1.0, 0.0)
# PyBullet wants mass on every link; the massless grasp marker gets a gram, which the gravity model
# counts like any other link.
_MARKER = Inertial(1e-3, np.zeros(3), 1e-9 * np.eye(3))


@dataclass(frozen=True, eq=False)
class Joint:
    """The joint from a link's parent: ``origin`` (4, 4) is the child frame in the parent frame at
    zero angle; a revolute joint turns the child about ``axis`` (child frame), a fixed one has none."""

    name: str
    parent: str
    origin: np.ndarray
    axis: tuple[float, float, float] | None = None
    limits: JointLimits | None = None


@dataclass(frozen=True, eq=False)
class Link:
    name: str
    joint: Joint | None  # None for the root
    inertial: Inertial
    shapes: tuple[Shape, ...]
    material: str  # "arm", "sensor" or "hand"


def robot_links(desc: RobotDescription) -> tuple[Link, ...]:
    """Every link, parents before children, the base first."""
    base = _solid_link(BASE_LINK, None, desc.base.mass_kg, desc.base.shapes, "arm")
    return (base, *_arm_links(desc), *_tool_links(desc))


def link_transforms(links: Sequence[Link], root: str, angles: Mapping[str, float] = {}) -> dict[str, np.ndarray]:
    """``link2root`` (4, 4) for ``root`` and every link it carries, the joints named in ``angles``
    at those angles (rad) and every other joint at zero."""
    poses = {root: np.eye(4)}
    for link in links:
        joint = link.joint
        if joint is not None and joint.parent in poses:
            pose = poses[joint.parent] @ joint.origin
            if joint.name in angles:
                pose = pose @ rotation_about(joint.axis, angles[joint.name])
            poses[link.name] = pose
    return poses


def carried_inertial(links: Sequence[Link], root: str) -> Inertial:
    """Mass properties of everything ``root`` carries (root itself excluded), joints at zero, in root's frame."""
    poses = link_transforms(links, root)
    return combined(transformed(link.inertial, poses[link.name]) for link in links
                    if link.name in poses and link.name != root)


def _arm_links(desc: RobotDescription) -> Iterator[Link]:
    # Rz(theta) Tz(d) Tx(a) Rx(alpha) = Tz(d) Rx(alpha) [theta about Rx(-alpha) z] Tx(a): the joint
    # origin is Tz(d) Rx(alpha) after the previous link's Tx(a), and the axis is (0, sin, cos alpha).
    arm = desc.arm
    parent, parent_offset = BASE_LINK, translation((0.0, 0.0, arm.j1_height_m))
    rows = zip(ARM_LINKS, ARM_JOINTS, arm.dh.tolist(), arm.position_limits_rad.tolist(),
               arm.velocity_limits_rad_s.tolist(), arm.motor_torque_limits_n_m.tolist(), arm.links)
    for name, joint_name, (a, alpha, d), (lower, upper), velocity, torque, body in rows:
        joint = Joint(joint_name, parent, parent_offset @ translation((0.0, 0.0, d)) @ rotation_x(alpha),
                      (0.0, np.sin(alpha), np.cos(alpha)), JointLimits(lower, upper, velocity, torque))
        shapes = tuple(_moved(shape, (a, 0.0, 0.0)) for shape in body.shapes)
        yield _solid_link(name, joint, body.mass_kg, shapes, "arm")
        parent, parent_offset = name, translation((a, 0.0, 0.0))


def _tool_links(desc: RobotDescription) -> Iterator[Link]:
    sensor, hand = desc.ft_sensor, desc.hand
    half_thickness = translation((0.0, 0.0, sensor.thickness_m / 2))
    sensor_shape = Cylinder(sensor.radius_m, sensor.thickness_m, "z", (0.0, 0.0, 0.0))
    yield _solid_link(FT_SENSOR_LINK, Joint(FT_JOINT, FLANGE_LINK, half_thickness), sensor.mass_kg,
                      (sensor_shape,), "sensor")
    mount = half_thickness @ rotation_z(hand.mount_yaw_rad)
    yield _solid_link(PALM_LINK, Joint("bh_mount_joint", FT_SENSOR_LINK, mount), hand.palm.mass_kg,
                      hand.palm.shapes, "hand")
    for n in range(1, len(hand.fingers) + 1):
        yield from _finger_links(desc, n)
    yield Link(GRASP_LINK, Joint("grasp_frame_joint", PALM_LINK, translation((0.0, 0.0, hand.grasp_height_m))),
               _MARKER, (), "hand")


def _finger_links(desc: RobotDescription, n: int) -> Iterator[Link]:
    hand, geometry = desc.hand, desc.hand.finger
    finger = hand.fingers[n - 1]
    knuckle, (inner, outer) = f"bh_f{n}_knuckle", FINGER_LINKS[n - 1]
    knuckle2palm = (translation((*finger.spread_axis_xy_m, geometry.knuckle_height_m))
                    @ rotation_z(finger.knuckle_yaw_rad))
    if finger.spread_sign:
        knuckle_joint = Joint(SPREAD_JOINTS[n - 1], PALM_LINK, knuckle2palm, (0.0, 0.0, float(finger.spread_sign)),
                              hand.spread)
    else:
        knuckle_joint = Joint(f"bh_f{n}_knuckle_joint", PALM_LINK, knuckle2palm)
    yield _solid_link(knuckle, knuckle_joint, geometry.knuckle_mass_kg,
                      (Box(geometry.knuckle_box_m, (geometry.knuckle_radius_m, 0.0, 0.0)),), "hand")
    # open (0), a finger lies flat in the palm's plane, pointing away from it (Barrett's kinematics):
    # closing turns it up past the palm normal, and at 140 deg the inner links meet over the palm
    flat = translation((geometry.knuckle_radius_m, 0.0, 0.0)) @ rotation_y(np.pi / 2)
    yield _solid_link(inner, Joint(INNER_JOINTS[n - 1], knuckle, flat, _CLOSING_AXIS, hand.inner),
                      geometry.inner_mass_kg, (_phalanx(geometry, geometry.inner_length_m),), "hand")
    prebend = translation((0.0, 0.0, geometry.inner_length_m)) @ rotation_y(-geometry.outer_prebend_rad)
    yield _solid_link(outer, Joint(OUTER_JOINTS[n - 1], inner, prebend, _CLOSING_AXIS, hand.outer),
                      geometry.outer_mass_kg, (_phalanx(geometry, geometry.outer_length_m),), "hand")


def _phalanx(geometry: FingerGeometry, length_m: float) -> Box:
    """A finger link from its joint along z; its -x face is the pad."""
    return Box((geometry.thickness_m, geometry.width_m, length_m), (0.0, 0.0, length_m / 2))


def _solid_link(name: str, joint: Joint | None, mass_kg: float, shapes: tuple[Shape, ...], material: str) -> Link:
    return Link(name, joint, shapes_inertial(mass_kg, shapes), shapes, material)


def _moved(shape: Shape, offset_m) -> Shape:
    return replace(shape, center_m=tuple(float(c) for c in np.add(shape.center_m, offset_m)))
