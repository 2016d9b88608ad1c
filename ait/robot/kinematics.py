"""The WAM's kinematic and gravity model: what the servo computes at 500 Hz, so its per-step parts are
compiled (:mod:`ait.compiled`).

Conventions: SI units, radians, joint order J1..J7. Every pose is in the world frame (the WAM base
frame: origin at the centre of the base mounting plate, x toward the table, z up). Frames 0..7 are
the standard (Spong) DH frames: frame 0 is the J1/J2 frame, 0.346 m above the plate, joint i turns
about the z axis of frame i-1, and frame 7 is the flange. The grasp frame is the hand frame (on the
F/T sensor face, turned pi/2 about the flange z) moved 0.12 m out of the palm along its z.

Gravity counts each arm link's mass at its centre of mass, the F/T sensor and the hand as one
lumped mass fixed to link 7 (fingers open: closing them moves about 0.6 kg by a few cm), and an
optional payload at the grasp frame. The joint-space inertia counts the same bodies with their
inertia tensors, each drive's reflected inertia on its joint, and the payload as a point mass.
"""

import functools
from dataclasses import dataclass

import numpy as np

from ait.compiled import T3, T4, F, M, V, compiled
from ait.robot.description import N_ARM_JOINTS, RobotDescription
from ait.robot.inertia import combined, shapes_inertial
from ait.robot.links import FLANGE_LINK, GRASP_LINK, carried_inertial, link_transforms, robot_links
from ait.robot.transforms import translation

STANDARD_GRAVITY_M_S2 = 9.81


def link_frames(desc: RobotDescription, q) -> np.ndarray:
    """``frame2world`` for DH frames 0..7, shape (8, 4, 4); for joint vectors (n, 7), shape (n, 8, 4, 4)
    (the servo needs the frames of its reference and of the arm at 500 Hz)."""
    q = _joint_vectors(q)
    model = _model(desc)
    frames = _dh_chain(q.reshape(-1, N_ARM_JOINTS), model.dh_cos, model.dh_sin, model.dh_fixed, model.frame0)
    return frames[0] if q.ndim == 1 else frames


@compiled(T4(M, T3, T3, T3, M))
def _dh_chain(q, dh_cos, dh_sin, dh_fixed, frame0):
    """frame_{i+1} = frame_i (cos q_i dh_cos_i + sin q_i dh_sin_i + dh_fixed_i)."""
    n = q.shape[0]
    frames = np.empty((n, N_ARM_JOINTS + 1, 4, 4))
    step = np.empty((4, 4))
    for k in range(n):
        frames[k, 0] = frame0
        for i in range(N_ARM_JOINTS):
            cos, sin = np.cos(q[k, i]), np.sin(q[k, i])
            for r in range(4):
                for c in range(4):
                    step[r, c] = cos * dh_cos[i, r, c] + sin * dh_sin[i, r, c] + dh_fixed[i, r, c]
            for r in range(4):
                for c in range(4):
                    total = 0.0
                    for j in range(4):
                        total += frames[k, i, r, j] * step[j, c]
                    frames[k, i + 1, r, c] = total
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
    """Joint torques (7,) N m that hold the arm against gravity: sum of J_com_i^T m_i g z."""
    return frames_gravity_torques(desc, link_frames(desc, q), g, payload_kg)


def frames_gravity_torques(desc: RobotDescription, frames: np.ndarray, g: float = STANDARD_GRAVITY_M_S2,
                           payload_kg: float = 0.0) -> np.ndarray:
    """``gravity_torques`` from the DH frames 0..7 (``link_frames``), for a controller that has them already."""
    model = _model(desc)
    return _carried_gravity_torques(frames, model.first_moments, model.payload_moment, payload_kg, g)


@compiled(V(T3, M, M, F, F))
def _carried_gravity_torques(frames, first_moments, payload_moment, payload_kg, g):
    """Joint j carries every mass outboard of it, so its torque is the z component of
    z_{j-1} x (first moment - carried mass * o_{j-1}), with the moments and masses summed from the tip."""
    torques = np.empty(N_ARM_JOINTS)
    moment_x = moment_y = mass = 0.0
    for j in range(N_ARM_JOINTS - 1, -1, -1):
        link, axis = frames[j + 1], frames[j]
        m = first_moments[j] + payload_kg * payload_moment[j]  # m (com, 1) in link j's frame
        moment_x += link[0, 0] * m[0] + link[0, 1] * m[1] + link[0, 2] * m[2] + link[0, 3] * m[3]
        moment_y += link[1, 0] * m[0] + link[1, 1] * m[1] + link[1, 2] * m[2] + link[1, 3] * m[3]
        mass += m[3]
        arm_x, arm_y = moment_x - mass * axis[0, 3], moment_y - mass * axis[1, 3]
        torques[j] = g * (axis[0, 2] * arm_y - axis[1, 2] * arm_x)
    return torques


def mass_matrix(desc: RobotDescription, q, payload_kg: float = 0.0) -> np.ndarray:
    """The joint-space inertia M(q) (7, 7) kg m^2: the torques M qdd accelerate the arm by qdd (at rest:
    without the velocity terms)."""
    return frames_mass_matrix(desc, link_frames(desc, q), payload_kg)


def frames_mass_matrix(desc: RobotDescription, frames: np.ndarray, payload_kg: float = 0.0) -> np.ndarray:
    """``mass_matrix`` from the DH frames 0..7 (``link_frames``), for a controller that has them already."""
    model = _model(desc)
    return _mass_matrix(frames, model.first_moments, model.inertias, model.rotor_inertias, model.payload_moment,
                        payload_kg)


@compiled(M(T3, M, T3, V, M, F))
def _mass_matrix(frames, first_moments, inertias, rotor_inertias, payload_moment, payload_kg):
    """The drives on the diagonal, plus each body's m Jv^T Jv + Jw^T I Jw at its centre of mass in world
    axes: joint j's columns are z_{j-1} x (com - o_{j-1}) and z_{j-1}; the payload is a point mass on link 7."""
    n = N_ARM_JOINTS
    inertia = np.zeros((n, n))
    for i in range(n):
        inertia[i, i] = rotor_inertias[i]
    linear, turned, tensor, com = np.empty((3, n)), np.empty((3, n)), np.empty((3, 3)), np.empty(3)
    for body in range(n + 1):  # the links, then the payload
        link = frames[min(body + 1, n)]
        if body < n:
            mass, local, body_tensor = first_moments[body, 3], first_moments[body, :3] / first_moments[body, 3], \
                inertias[body]
        else:
            mass, local, body_tensor = payload_kg, payload_moment[n - 1, :3], np.zeros((3, 3))
        for r in range(3):  # the centre of mass and the tensor in world axes: R c + o, R I R^T
            com[r] = link[r, 3] + link[r, 0] * local[0] + link[r, 1] * local[1] + link[r, 2] * local[2]
            for c in range(3):
                total = 0.0
                for a in range(3):
                    for b in range(3):
                        total += link[r, a] * body_tensor[a, b] * link[c, b]
                tensor[r, c] = total
        joints = min(body + 1, n)
        for j in range(joints):
            zx, zy, zz = frames[j, 0, 2], frames[j, 1, 2], frames[j, 2, 2]
            ax, ay, az = com[0] - frames[j, 0, 3], com[1] - frames[j, 1, 3], com[2] - frames[j, 2, 3]
            linear[0, j], linear[1, j], linear[2, j] = zy * az - zz * ay, zz * ax - zx * az, zx * ay - zy * ax
            for r in range(3):
                turned[r, j] = tensor[r, 0] * zx + tensor[r, 1] * zy + tensor[r, 2] * zz
        for j in range(joints):
            for k in range(joints):
                inertia[j, k] += (mass * (linear[0, j] * linear[0, k] + linear[1, j] * linear[1, k]
                                          + linear[2, j] * linear[2, k])
                                  + frames[j, 0, 2] * turned[0, k] + frames[j, 1, 2] * turned[1, k]
                                  + frames[j, 2, 2] * turned[2, k])
    return inertia


def potential_energy(desc: RobotDescription, q, g: float = STANDARD_GRAVITY_M_S2,
                     payload_kg: float = 0.0) -> float:
    """Gravitational potential energy (J) above the world origin; ``gravity_torques`` is its gradient."""
    return g * float(_first_moments(desc, link_frames(desc, q), payload_kg)[:, 2].sum())


@dataclass(frozen=True, eq=False)
class _Model:
    grasp2flange: np.ndarray  # (4, 4)
    first_moments: np.ndarray  # (7, 4): m_i (com_i, 1) kg m, kg in DH frame i; link 7 with the sensor and hand
    payload_moment: np.ndarray  # (7, 4): the same for 1 kg at the grasp frame (on link 7)
    inertias: np.ndarray  # (7, 3, 3): kg m^2 about each link's centre of mass, in DH frame i's axes
    rotor_inertias: np.ndarray  # (7,): each drive's, reflected to its joint
    frame0: np.ndarray  # (4, 4): DH frame 0 in the world
    # the standard DH transforms Rz(q) Tz(d) Tx(a) Rx(alpha) are cos q dh_cos + sin q dh_sin + dh_fixed, (7, 4, 4)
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
    dh_cos, dh_sin, dh_fixed = np.zeros((3, N_ARM_JOINTS, 4, 4))
    dh_cos[:, 0, 0], dh_sin[:, 1, 0] = 1.0, 1.0
    dh_sin[:, 0, 1], dh_cos[:, 1, 1] = -np.cos(alpha_rad), np.cos(alpha_rad)
    dh_sin[:, 0, 2], dh_cos[:, 1, 2] = np.sin(alpha_rad), -np.sin(alpha_rad)
    dh_cos[:, 0, 3], dh_sin[:, 1, 3] = a_m, a_m
    dh_fixed[:, 2, 1], dh_fixed[:, 2, 2], dh_fixed[:, 2, 3], dh_fixed[:, 3, 3] = (
        np.sin(alpha_rad), np.cos(alpha_rad), d_m, 1.0)
    grasp2flange = link_transforms(links, FLANGE_LINK)[GRASP_LINK]
    payload_moment = np.zeros((N_ARM_JOINTS, 4))
    payload_moment[-1] = grasp2flange[:, 3]
    return _Model(
        grasp2flange=grasp2flange,
        first_moments=np.array([inertial.mass_kg * np.append(inertial.com_m, 1.0) for inertial in inertials]),
        payload_moment=payload_moment,
        inertias=np.array([inertial.inertia_kg_m2 for inertial in inertials]),
        rotor_inertias=np.array(desc.arm.rotor_inertia_kg_m2, dtype=float),
        frame0=translation((0.0, 0.0, desc.arm.j1_height_m)),
        dh_cos=dh_cos, dh_sin=dh_sin, dh_fixed=dh_fixed,
    )


def _first_moments(desc: RobotDescription, frames: np.ndarray, payload_kg: float) -> np.ndarray:
    """Each link's first moment and mass, m_i (com_i, 1) (7, 4) kg m and kg in the world, the payload on link 7:
    homogeneous, so that one product with the frames places them all."""
    model = _model(desc)
    moments = model.first_moments + payload_kg * model.payload_moment
    return (frames[1:] @ moments[:, :, None])[:, :, 0]


@compiled(M(T3, V))
def point_jacobian(frames: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Geometric Jacobian (6, n) of a point fixed to link n, from DH frames 0..n (``link_frames(...)[:n + 1]``):
    joint j turns about z of frame j-1, so its column is (z x (point - o), z). For a controller that has
    the frames already."""
    n = frames.shape[0] - 1
    jac = np.empty((6, n))
    for j in range(n):
        zx, zy, zz = frames[j, 0, 2], frames[j, 1, 2], frames[j, 2, 2]
        ax, ay, az = point[0] - frames[j, 0, 3], point[1] - frames[j, 1, 3], point[2] - frames[j, 2, 3]
        jac[0, j], jac[1, j], jac[2, j] = zy * az - zz * ay, zz * ax - zx * az, zx * ay - zy * ax
        jac[3, j], jac[4, j], jac[5, j] = zx, zy, zz
    return jac


def _joint_vectors(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim not in (1, 2) or q.shape[-1] != N_ARM_JOINTS:
        raise ValueError(f"expected {N_ARM_JOINTS} joint angles (or rows of them), got shape {q.shape}")
    return q
