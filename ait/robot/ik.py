"""Inverse kinematics of the grasp frame by damped least squares, many goal poses at once.

The assistance asks whether each grasp of each object is a pose the arm can take (the paper's
c_kin); the goals are independent, so they iterate side by side in one batch, at about the cost of
one. Joint limits are kept by clipping every step: a goal reached only past a limit is not reached.
The rotation errors come from ``ait.quaternions`` (scipy's formulas, to the bit) and the Jacobians
from ``point_jacobian`` (compiled): on a few goals scipy's Rotation and ``np.cross`` cost most of an
iteration.
"""

from dataclasses import dataclass

import numpy as np

from ait import quaternions
from ait.robot.description import RobotDescription
from ait.robot.kinematics import flange_pose, grasp_pose, link_frames, point_jacobian
from ait.runtime.params import param


@dataclass(frozen=True)
class IkParams:
    iterations: int = param(60, "damped least-squares steps per goal at the most")
    damping: float = param(1e-3, "lambda of the least squares, m^2")
    position_tolerance_m: float = param(2e-3, "a goal is reached within this distance")
    rotation_tolerance_rad: float = param(0.02, "and within this angle")
    max_step_rad: float = param(0.3, "per step and joint at the most, for the linearisation to hold")


def solve_grasp_poses(desc: RobotDescription, goals: np.ndarray, seed_rad: np.ndarray, lower_rad: np.ndarray,
                      upper_rad: np.ndarray, params: IkParams = IkParams()) -> tuple[np.ndarray, np.ndarray]:
    """For (n, 4, 4) grasp2world goals: (n,) reached within the tolerances, and the (n, 7) joint angles,
    starting every goal from ``seed_rad`` (the arm's current angles: the nearest solution)."""
    goals = np.asarray(goals, dtype=float).reshape(-1, 4, 4)
    n = len(goals)
    grasp2flange = np.linalg.inv(flange_pose(desc, seed_rad)) @ grasp_pose(desc, seed_rad)
    q = np.tile(np.clip(seed_rad, lower_rad, upper_rad), (n, 1))
    reached = np.zeros(n, dtype=bool)
    identity = params.damping * np.eye(6)
    for _ in range(params.iterations + 1):
        frames = link_frames(desc, q).reshape(n, -1, 4, 4)
        pose = frames[:, -1] @ grasp2flange
        position_error = goals[:, :3, 3] - pose[:, :3, 3]
        rotation_error = np.array([quaternions.rotation_vector(quaternions.from_matrix(turn))
                                   for turn in goals[:, :3, :3] @ pose[:, :3, :3].transpose(0, 2, 1)])
        reached = ((np.linalg.norm(position_error, axis=1) <= params.position_tolerance_m)
                   & (np.linalg.norm(rotation_error, axis=1) <= params.rotation_tolerance_rad))
        if reached.all():
            break
        # (n, 6, 7), laid out as (n, 7, 6) transposed: the products below then round as they always have
        jac = np.array([point_jacobian(f, p[:3, 3]).T for f, p in zip(frames, pose)]).transpose(0, 2, 1)
        error = np.concatenate([position_error, rotation_error], axis=1)[:, :, None]
        step = (jac.transpose(0, 2, 1) @ np.linalg.solve(jac @ jac.transpose(0, 2, 1) + identity, error))[:, :, 0]
        step[reached] = 0.0
        q = np.clip(q + step.clip(-params.max_step_rad, params.max_step_rad), lower_rad, upper_rad)
    return reached, q
