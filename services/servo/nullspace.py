"""Secondary objectives, as joint velocities for the nullspace of the task Jacobian.

The WAM has one redundant degree of freedom: the elbow's swivel about the shoulder-wrist line.
Moving in the nullspace of the grasp Jacobian swivels it without moving the hand. Two objectives
share it: a pull toward the neutral pose, whose manipulability is good (the wrist away from its
J6 = 0 singularity, the elbow bent), and a quadratic hinge penalty on the elbow's height above the
table. The elbow (DH frame 3) moves only with the joints above it, J1..J3, so the penalty's gradient
lives in those joints; projected into the task nullspace, it is the part of the swivel that raises
the elbow, and the hand's motion keeps priority.
"""

import numpy as np

from ait.robot.kinematics import point_jacobian

ELBOW_FRAME = 3  # DH frame 3's origin, on the J4 axis: the elbow


def toward_pose(q: np.ndarray, preferred: np.ndarray, gain_per_s: float) -> np.ndarray:
    """Joint velocities (rad/s) toward a preferred configuration."""
    return gain_per_s * (preferred - q)


def elbow_height_gradient(frames: np.ndarray) -> np.ndarray:
    """d(elbow z)/dq (7,), m/rad, from the DH frames 0..7 (``link_frames``); zero beyond J3."""
    gradient = np.zeros(frames.shape[0] - 1)
    gradient[:ELBOW_FRAME] = point_jacobian(frames[:ELBOW_FRAME + 1], frames[ELBOW_FRAME, :3, 3])[2]
    return gradient


def away_from_table(frames: np.ndarray, table_height_m: float, margin_m: float, gain_per_m_s: float) -> np.ndarray:
    """Joint velocities (rad/s) down the gradient of the penalty 0.5 max(0, margin - height)^2: gain x
    (margin - height) x d(height)/dq while the elbow is below the margin, zero above it."""
    deficit = margin_m - (frames[ELBOW_FRAME, 2, 3] - table_height_m)
    return gain_per_m_s * deficit * elbow_height_gradient(frames) if deficit > 0.0 else np.zeros(frames.shape[0] - 1)
