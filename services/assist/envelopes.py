"""Capture envelopes (the paper's "Capture Envelopes: Grasp Inference"): which grasp of an object
the user is heading for, and how far along its approach the hand is.

Each grasp g has a pose G = (R_G, x_G), an approach direction d_g and a launch point
x_L = x_G - l d_g. The envelope is a truncated cone on the segment from x_G to x_L, ``radius_m``
wide at the grasp and widening by the half angle toward the launch point. The progress
t = (x_E - x_G)^T (x_L - x_G) / ||x_L - x_G||^2 is 1 at the launch point and 0 at the grasp. (The
paper prints (x_G - x_E)^T (x_L - x_G) / ||x_L - x_E||^2, which is infinite at the launch point and
negative inside the cone: a typo for the projection its text describes.) A hand beyond the launch
point is outside; one that overshot the grasp (t < 0) stays inside within ``radius_m`` of it (a
cap on the cone's narrow end), and is guided back out to the grasp pose rather than dropped: a
noisy final approach often goes a centimetre past, and losing the assistance there left the user
closing the hand off-centre.

c_g = k_t c_tran / (k_r c_rot) + c_kin, with c_tran = max(t, 0) inside and infinity outside,
c_rot = |q_G . q_E| (1 for the same orientation, 0 half a turn away) and c_kin = 0 for a pose the
arm can reach, infinity otherwise.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ait import quaternions
from ait.model_library.objects import Grasp
from ait.runtime.params import param


@dataclass(frozen=True, eq=False)
class Envelope:
    """One grasp of one object, in the world frame."""

    name: str
    grasp_m: np.ndarray  # (3,) x_G
    launch_m: np.ndarray  # (3,) x_L
    orientation_xyzw: np.ndarray  # (4,) R_G, grasp frame to world
    half_angle_rad: float
    radius_m: float


@dataclass(frozen=True)
class CostGains:
    k_t: float = param(1.0, "weight of the translation cost c_tran = t")
    k_r: float = param(1.0, "weight of the orientation similarity c_rot")


def world_envelopes(grasps: Sequence[Grasp], position_m, orientation_xyzw) -> list[Envelope]:
    """The envelopes of an object's grasps (object frame) with the object at this pose; all grasps
    turned at once, since this runs every cycle on the goal's grasps."""
    object2world = quaternions.to_matrix(orientation_xyzw)
    position_m = np.asarray(position_m, dtype=float)
    at = position_m + np.array([g.position_m for g in grasps]) @ object2world.T
    launch = position_m + np.array([g.launch_point_m for g in grasps]) @ object2world.T
    turned = quaternions.multiply(orientation_xyzw, np.array([g.orientation for g in grasps]))
    return [Envelope(g.name, at[i], launch[i], turned[i], g.cone.half_angle_rad, g.cone.radius_m)
            for i, g in enumerate(grasps)]


def progress(envelope: Envelope, hand_m: np.ndarray) -> float:
    """t: the hand's position projected on the approach, 1 at the launch point, 0 at the grasp."""
    axis = envelope.launch_m - envelope.grasp_m
    return float(np.dot(hand_m - envelope.grasp_m, axis) / np.dot(axis, axis))


def in_envelope(envelope: Envelope, hand_m: np.ndarray) -> bool:
    t = progress(envelope, hand_m)
    if t < 0.0:
        return bool(np.linalg.norm(hand_m - envelope.grasp_m) <= envelope.radius_m)
    if t > 1.0:
        return False
    axis = envelope.launch_m - envelope.grasp_m
    length = math.sqrt(float(np.dot(axis, axis)))
    off_axis = np.linalg.norm(hand_m - (envelope.grasp_m + t * axis))
    return bool(off_axis <= envelope.radius_m + t * length * math.tan(envelope.half_angle_rad))


def translation_cost(envelope: Envelope, hand_m: np.ndarray) -> float:
    return max(progress(envelope, hand_m), 0.0) if in_envelope(envelope, hand_m) else math.inf


def rotation_cost(grasp_xyzw: np.ndarray, hand_xyzw: np.ndarray) -> float:
    """|q_G . q_E|: cos of half the angle between the two orientations (q and -q are one rotation)."""
    return abs(float(np.dot(grasp_xyzw, hand_xyzw)))


def grasp_cost(envelope: Envelope, hand_m: np.ndarray, hand_xyzw: np.ndarray, feasible: bool,
               gains: CostGains = CostGains()) -> float:
    if not feasible:
        return math.inf
    c_tran = translation_cost(envelope, hand_m)
    if math.isinf(c_tran):
        return math.inf
    c_rot = rotation_cost(envelope.orientation_xyzw, hand_xyzw)
    return gains.k_t * c_tran / (gains.k_r * c_rot) if c_rot > 0.0 else math.inf


def ranked(envelopes: Sequence[Envelope], hand_m: np.ndarray, hand_xyzw: np.ndarray, feasible: Sequence[bool],
           threshold: float, gains: CostGains = CostGains()) -> list[tuple[float, Envelope]]:
    """(cost, envelope) of the grasps within the cost threshold, cheapest first: the first is A's."""
    costs = [(grasp_cost(e, hand_m, hand_xyzw, ok, gains), i) for i, (e, ok) in enumerate(zip(envelopes, feasible))]
    return [(cost, envelopes[i]) for cost, i in sorted(costs) if cost <= threshold]
