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
_NEXT, _AFTER_NEXT = np.array([1, 2, 0]), np.array([2, 0, 1])  # the index arrays of a cross product, made once


def link_frames(desc: RobotDescription, q) -> np.ndarray:
    """``frame2world`` for DH frames 0..7, shape (8, 4, 4); for joint vectors (n, 7), shape (n, 8, 4, 4),
    at about the cost of one (the servo needs the frames of its reference and of the arm at 500 Hz)."""
    q = _joint_vectors(q)
    model = _model(desc)
    angles = q.reshape(-1, N_ARM_JOINTS).T[..., None, None]  # (7, n, 1, 1): joints first, frames[i] a plain index
    steps = np.cos(angles) * model.dh_cos + np.sin(angles) * model.dh_sin + model.dh_fixed
    frames = np.empty((N_ARM_JOINTS + 1, angles.shape[1], 4, 4))
    frames[0] = model.frame0
    for i in range(N_ARM_JOINTS):
        np.matmul(frames[i], steps[i], out=frames[i + 1])
    frames = frames.swapaxes(0, 1)
    return frames[0] if q.ndim == 1 else frames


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
    """Joint torques (7,) N m that hold the arm against gravity: sum of J_com_i^T m_i g z."""
    return frames_gravity_torques(desc, link_frames(desc, q), g, payload_kg)


def frames_gravity_torques(desc: RobotDescription, frames: np.ndarray, g: float = STANDARD_GRAVITY_M_S2,
                           payload_kg: float = 0.0) -> np.ndarray:
    """``gravity_torques`` from the DH frames 0..7 (``link_frames``), for a controller that has them already.

    Joint j carries every mass outboard of it, so its torque is the z component of
    z_{j-1} x (first moment - carried mass * o_{j-1}), with the moments and masses summed from the tip.
    """
    carried = _model(desc).outboard_sums @ _first_moments(desc, frames, payload_kg)
    axes = frames[:-1, :3, 2]
    arms = carried[:, :3] - carried[:, 3:] * frames[:-1, :3, 3]
    return g * (axes[:, 0] * arms[:, 1] - axes[:, 1] * arms[:, 0])


def potential_energy(desc: RobotDescription, q, g: float = STANDARD_GRAVITY_M_S2,
                     payload_kg: float = 0.0) -> float:
    """Gravitational potential energy (J) above the world origin; ``gravity_torques`` is its gradient."""
    return g * float(_first_moments(desc, link_frames(desc, q), payload_kg)[:, 2].sum())


@dataclass(frozen=True, eq=False)
class _Model:
    grasp2flange: np.ndarray  # (4, 4)
    first_moments: np.ndarray  # (7, 4): m_i (com_i, 1) kg m, kg in DH frame i; link 7 with the sensor and hand
    payload_moment: np.ndarray  # (7, 4): the same for 1 kg at the grasp frame (on link 7)
    outboard_sums: np.ndarray  # (7, 7): row j sums links j..7, what joint j carries
    frame0: np.ndarray  # (4, 4): DH frame 0 in the world
    # the standard DH transforms Rz(q) Tz(d) Tx(a) Rx(alpha) are cos q dh_cos + sin q dh_sin + dh_fixed, (7, 1, 4, 4)
    dh_cos: np.ndarray
    dh_sin: np.ndarray
    dh_fixed: np.ndarray


@functools.cache
def _model(desc: RobotDescription) -> _Model:
    """What the model takes from the link tree, worked out once per description."""
    links = robot_links(desc)
    inertials = [shapes_inertial(body.mass_kg, body.shapes) for body in desc.arm.links]
    inertials[-1] = combined([inertials[-1], carried_inertial(links, FLANGE_LINK)])
    a_m, alpha_rad, d_m = desc.arm.dh.T
    dh_cos, dh_sin, dh_fixed = np.zeros((3, N_ARM_JOINTS, 1, 4, 4))
    dh_cos[:, 0, 0, 0], dh_sin[:, 0, 1, 0] = 1.0, 1.0
    dh_sin[:, 0, 0, 1], dh_cos[:, 0, 1, 1] = -np.cos(alpha_rad), np.cos(alpha_rad)
    dh_sin[:, 0, 0, 2], dh_cos[:, 0, 1, 2] = np.sin(alpha_rad), -np.sin(alpha_rad)
    dh_cos[:, 0, 0, 3], dh_sin[:, 0, 1, 3] = a_m, a_m
    dh_fixed[:, 0, 2, 1], dh_fixed[:, 0, 2, 2], dh_fixed[:, 0, 2, 3], dh_fixed[:, 0, 3, 3] = (
        np.sin(alpha_rad), np.cos(alpha_rad), d_m, 1.0)
    grasp2flange = rest_transforms(links, FLANGE_LINK)[GRASP_LINK]
    payload_moment = np.zeros((N_ARM_JOINTS, 4))
    payload_moment[-1] = grasp2flange[:, 3]
    return _Model(
        grasp2flange=grasp2flange,
        first_moments=np.array([inertial.mass_kg * np.append(inertial.com_m, 1.0) for inertial in inertials]),
        payload_moment=payload_moment,
        outboard_sums=np.triu(np.ones((N_ARM_JOINTS, N_ARM_JOINTS))),
        frame0=translation((0.0, 0.0, desc.arm.j1_height_m)),
        dh_cos=dh_cos, dh_sin=dh_sin, dh_fixed=dh_fixed,
    )


def _first_moments(desc: RobotDescription, frames: np.ndarray, payload_kg: float) -> np.ndarray:
    """Each link's first moment and mass, m_i (com_i, 1) (7, 4) kg m and kg in the world, the payload on link 7:
    homogeneous, so that one product with the frames places them all."""
    model = _model(desc)
    moments = model.first_moments + payload_kg * model.payload_moment
    return (frames[1:] @ moments[:, :, None])[:, :, 0]


def point_jacobian(frames: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Geometric Jacobian (6, n) of a point fixed to link n, from DH frames 0..n (``link_frames(...)[:n + 1]``):
    joint j turns about z of frame j-1. For a controller that has the frames already."""
    axes, arms = frames[:-1, :3, 2].T, point[:, None] - frames[:-1, :3, 3].T
    linear = axes[_NEXT] * arms[_AFTER_NEXT] - axes[_AFTER_NEXT] * arms[_NEXT]  # axes x arms; np.cross is slow
    return np.concatenate((linear, axes))


def _joint_vectors(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim not in (1, 2) or q.shape[-1] != N_ARM_JOINTS:
        raise ValueError(f"expected {N_ARM_JOINTS} joint angles (or rows of them), got shape {q.shape}")
    return q
