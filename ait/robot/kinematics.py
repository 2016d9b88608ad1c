"""The WAM's kinematic and gravity model, pure numpy: what the servo computes at 500 Hz.

Conventions: SI units, radians, joint order J1..J7. Every pose is in the world frame (the WAM base
frame: origin at the centre of the base mounting plate, x toward the table, z up). Frames 0..7 are
the standard (Spong) DH frames: frame 0 is the J1/J2 frame, 0.346 m above the plate, joint i turns
about the z axis of frame i-1, and frame 7 is the flange. The grasp frame is the hand frame (on the
F/T sensor face, turned pi/2 about the flange z) moved 0.12 m out of the palm along its z.

Gravity counts each arm link's mass at its centre of mass, the F/T sensor and the hand as one
lumped mass fixed to link 7 (fingers open: closing them moves about 0.6 kg by a few cm), and an
optional payload at the grasp frame.
"""

import functools
from dataclasses import dataclass

import numpy as np

from ait.robot.description import N_ARM_JOINTS, RobotDescription
from ait.robot.inertia import combined, shapes_inertial
from ait.robot.links import FLANGE_LINK, GRASP_LINK, carried_inertial, rest_transforms, robot_links
from ait.robot.transforms import translation

STANDARD_GRAVITY_M_S2 = 9.81


def link_frames(desc: RobotDescription, q) -> np.ndarray:
    """``frame2world`` for DH frames 0..7, shape (8, 4, 4)."""
    q = _joint_vector(q)
    model = _model(desc)
    # the seven standard DH transforms Rz(q) Tz(d) Tx(a) Rx(alpha) at once (the servo needs them at 500 Hz)
    cos_q, sin_q = np.cos(q), np.sin(q)
    steps = model.dh_template.copy()
    steps[:, 0, 0], steps[:, 1, 0] = cos_q, sin_q
    steps[:, 0, 1], steps[:, 1, 1] = -sin_q * model.cos_alpha, cos_q * model.cos_alpha
    steps[:, 0, 2], steps[:, 1, 2] = sin_q * model.sin_alpha, -cos_q * model.sin_alpha
    steps[:, 0, 3], steps[:, 1, 3] = model.a_m * cos_q, model.a_m * sin_q
    frames = np.empty((N_ARM_JOINTS + 1, 4, 4))
    frames[0] = model.frame0
    for i in range(N_ARM_JOINTS):
        frames[i + 1] = frames[i] @ steps[i]
    return frames


def flange_pose(desc: RobotDescription, q) -> np.ndarray:
    """``flange2world`` (4, 4): DH frame 7, z out of the flange."""
    return link_frames(desc, q)[-1]


def grasp_pose(desc: RobotDescription, q) -> np.ndarray:
    """``grasp2world`` (4, 4): z out of the palm, y toward the thumb (F3)."""
    return flange_pose(desc, q) @ _model(desc).grasp2flange


def elbow_position(desc: RobotDescription, q) -> np.ndarray:
    """The elbow (3,) m: origin of DH frame 3, on the J4 axis; the servo keeps it above the table."""
    return link_frames(desc, q)[3][:3, 3]


def jacobian(desc: RobotDescription, q, point: str = "grasp") -> np.ndarray:
    """Geometric Jacobian (6, 7) of the ``"grasp"`` or ``"flange"`` frame: rows (linear m/rad;
    angular rad/rad), world axes, the linear part at that frame's origin."""
    frames = link_frames(desc, q)
    tips = {"flange": frames[-1], "grasp": frames[-1] @ _model(desc).grasp2flange}
    if point not in tips:
        raise ValueError(f"point must be one of {sorted(tips)}, not {point!r}")
    return point_jacobian(frames, tips[point][:3, 3])


def gravity_torques(desc: RobotDescription, q, g: float = STANDARD_GRAVITY_M_S2,
                    payload_kg: float = 0.0) -> np.ndarray:
    """Joint torques (7,) N m that hold the arm against gravity: sum of J_com_i^T m_i g z.

    Joint j carries every mass outboard of it, so its torque is the z component of
    z_{j-1} x (first moment - carried mass * o_{j-1}), with cumulative sums from the tip.
    """
    frames = link_frames(desc, q)
    masses, moments = _link_masses(desc, frames, payload_kg)
    carried_mass, carried_moment = np.cumsum(masses[::-1])[::-1], np.cumsum(moments[::-1], axis=0)[::-1]
    axes = frames[:-1, :3, 2]
    arms = carried_moment - carried_mass[:, None] * frames[:-1, :3, 3]
    return g * (axes[:, 0] * arms[:, 1] - axes[:, 1] * arms[:, 0])


def potential_energy(desc: RobotDescription, q, g: float = STANDARD_GRAVITY_M_S2,
                     payload_kg: float = 0.0) -> float:
    """Gravitational potential energy (J) above the world origin; ``gravity_torques`` is its gradient."""
    _, moments = _link_masses(desc, link_frames(desc, q), payload_kg)
    return g * float(moments[:, 2].sum())


@dataclass(frozen=True, eq=False)
class _Model:
    grasp2flange: np.ndarray  # (4, 4)
    masses_kg: np.ndarray  # (7,): link i; link 7 with the sensor and hand it carries
    coms_m: np.ndarray  # (7, 3): centre of mass of each, in DH frame i
    frame0: np.ndarray  # (4, 4): DH frame 0 in the world
    a_m: np.ndarray  # (7,) DH a
    cos_alpha: np.ndarray  # (7,)
    sin_alpha: np.ndarray  # (7,)
    dh_template: np.ndarray  # (7, 4, 4): the joint-independent entries of each DH transform


@functools.cache
def _model(desc: RobotDescription) -> _Model:
    """What the model takes from the link tree, worked out once per description."""
    links = robot_links(desc)
    inertials = [shapes_inertial(body.mass_kg, body.shapes) for body in desc.arm.links]
    inertials[-1] = combined([inertials[-1], carried_inertial(links, FLANGE_LINK)])
    a_m, alpha_rad, d_m = desc.arm.dh.T
    template = np.zeros((N_ARM_JOINTS, 4, 4))
    template[:, 2, 1], template[:, 2, 2], template[:, 2, 3], template[:, 3, 3] = np.sin(alpha_rad), np.cos(alpha_rad), d_m, 1.0
    return _Model(
        grasp2flange=rest_transforms(links, FLANGE_LINK)[GRASP_LINK],
        masses_kg=np.array([inertial.mass_kg for inertial in inertials]),
        coms_m=np.array([inertial.com_m for inertial in inertials]),
        frame0=translation((0.0, 0.0, desc.arm.j1_height_m)),
        a_m=a_m, cos_alpha=np.cos(alpha_rad), sin_alpha=np.sin(alpha_rad), dh_template=template,
    )


def _link_masses(desc: RobotDescription, frames: np.ndarray, payload_kg: float) -> tuple[np.ndarray, np.ndarray]:
    """Mass (7,) kg of each link, the payload on link 7, and its first moment (7, 3) kg m in the world."""
    model = _model(desc)
    coms = np.einsum("nij,nj->ni", frames[1:, :3, :3], model.coms_m) + frames[1:, :3, 3]
    masses, moments = model.masses_kg.copy(), model.masses_kg[:, None] * coms
    masses[-1] += payload_kg
    moments[-1] += payload_kg * (frames[-1] @ model.grasp2flange)[:3, 3]
    return masses, moments


def point_jacobian(frames: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Geometric Jacobian (6, n) of a point fixed to link n, from DH frames 0..n (``link_frames(...)[:n + 1]``):
    joint j turns about z of frame j-1. For a controller that has the frames already."""
    axes, arms = frames[:-1, :3, 2].T, point[:, None] - frames[:-1, :3, 3].T
    linear = axes[[1, 2, 0]] * arms[[2, 0, 1]] - axes[[2, 0, 1]] * arms[[1, 2, 0]]  # axes x arms; np.cross is slow
    return np.vstack([linear, axes])


def _joint_vector(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape != (N_ARM_JOINTS,):
        raise ValueError(f"expected {N_ARM_JOINTS} joint angles, got shape {q.shape}")
    return q
