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
from services.assist.vectors import Vec3, difference, distance, dot


@dataclass(frozen=True, eq=False)
class Envelope:
    """One grasp of one object, in the world frame, in plain floats (tuples from
    ``world_envelopes``): the cost of every grasp of G* is worked out every cycle."""

    name: str
    grasp_m: Vec3  # x_G
    launch_m: Vec3  # x_L
    orientation_xyzw: Sequence[float]  # R_G, grasp frame to world
    half_angle_rad: float
    radius_m: float


@dataclass(frozen=True)
class CostGains:
    k_t: float = param(1.0, "weight of the translation cost c_tran = t")
    k_r: float = param(1.0, "weight of the orientation similarity c_rot")


def world_envelopes(grasps: Sequence[Grasp], position_m, orientation_xyzw) -> list[Envelope]:
    """The envelopes of an object's grasps (object frame) with the object at this pose; the grasps'
    positions and launch points turned all at once."""
    object2world = quaternions.to_matrix(orientation_xyzw)
    position_m = np.asarray(position_m, dtype=float)
    frames_m = np.array([g.position_m for g in grasps])
    launch_points_m = np.array([g.launch_point_m for g in grasps])
    at = (position_m + frames_m @ object2world.T).tolist()
    launch = (position_m + launch_points_m @ object2world.T).tolist()
    return [Envelope(g.name, tuple(at[i]), tuple(launch[i]), quaternions.multiply(orientation_xyzw, g.orientation),
                     g.cone.half_angle_rad, g.cone.radius_m) for i, g in enumerate(grasps)]


def progress(envelope: Envelope, hand_m: Vec3) -> float:
    """t: the hand's position projected on the approach, 1 at the launch point, 0 at the grasp."""
    axis = difference(envelope.launch_m, envelope.grasp_m)
    return dot(difference(hand_m, envelope.grasp_m), axis) / dot(axis, axis)


def in_envelope(envelope: Envelope, hand_m: Vec3) -> bool:
    return _inside(envelope, hand_m, progress(envelope, hand_m))


def _inside(envelope: Envelope, hand_m: Vec3, t: float) -> bool:
    """``in_envelope`` with the hand's progress t."""
    if t < 0.0:
        return distance(hand_m, envelope.grasp_m) <= envelope.radius_m
    if t > 1.0:
        return False
    axis = difference(envelope.launch_m, envelope.grasp_m)
    length = math.sqrt(dot(axis, axis))
    (gx, gy, gz), (ax, ay, az) = envelope.grasp_m, axis
    on_axis = (gx + t * ax, gy + t * ay, gz + t * az)
    return distance(hand_m, on_axis) <= envelope.radius_m + t * length * math.tan(envelope.half_angle_rad)


def translation_cost(envelope: Envelope, hand_m: Vec3) -> float:
    t = progress(envelope, hand_m)
    return max(t, 0.0) if _inside(envelope, hand_m, t) else math.inf


def rotation_cost(grasp_xyzw: Sequence[float], hand_xyzw: Sequence[float]) -> float:
    """|q_G . q_E|: cos of half the angle between the two orientations (q and -q are one rotation)."""
    return abs(quaternions.dot(grasp_xyzw, hand_xyzw))


def grasp_cost(envelope: Envelope, hand_m: Vec3, hand_xyzw: Sequence[float], feasible: bool,
               gains: CostGains = CostGains()) -> float:
    if not feasible:
        return math.inf
    c_tran = translation_cost(envelope, hand_m)
    if math.isinf(c_tran):
        return math.inf
    c_rot = rotation_cost(envelope.orientation_xyzw, hand_xyzw)
    return gains.k_t * c_tran / (gains.k_r * c_rot) if c_rot > 0.0 else math.inf


def ranked(envelopes: Sequence[Envelope], hand_m: Vec3, hand_xyzw: Sequence[float], feasible: Sequence[bool],
           threshold: float, gains: CostGains = CostGains()) -> list[tuple[float, Envelope]]:
    """(cost, envelope) of the grasps within the cost threshold, cheapest first: the first is A's."""
    costs = [(grasp_cost(e, hand_m, hand_xyzw, ok, gains), i) for i, (e, ok) in enumerate(zip(envelopes, feasible))]
    return [(cost, envelopes[i]) for cost, i in sorted(costs) if cost <= threshold]
