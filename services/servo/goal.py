"""Where the grasp frame should be: a goal position and orientation, moved by the target's modes,
and the twist that takes the reference there.

Translation and rotation follow their own modes with the same rules, on their own algebra
(vectors add; rotations compose). The goal is compared with the reference pose, the forward
kinematics of the integrated joint reference, so that the servo closes its loop on the reference
and the joint controller alone deals with the arm's dynamics.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ait import msgs
from services.servo.task_space import clip_norm, rotated, rotation_error

HOLD, VELOCITY, POSE = (msgs.servo_target_t.TARGET_HOLD, msgs.servo_target_t.TARGET_VELOCITY,
                        msgs.servo_target_t.TARGET_POSE)


@dataclass(frozen=True)
class Axis:
    """Translation or rotation: how goals are compared (a tangent vector) and moved by one."""

    difference: Callable[[np.ndarray, np.ndarray], np.ndarray]  # (goal, current) -> (3,)
    moved: Callable[[np.ndarray, np.ndarray], np.ndarray]  # (value, tangent) -> value


TRANSLATION = Axis(lambda goal, current: goal - current, lambda value, step: value + step)
ROTATION = Axis(rotation_error, rotated)


@dataclass(frozen=True)
class AxisCommand:
    """What a target asks of one axis; ``pose`` is a (3,) position or a 3x3 rotation."""

    mode: int
    pose: np.ndarray
    velocity: np.ndarray  # (3,) m/s or rad/s, world frame
    max_speed: float


@dataclass(frozen=True)
class Gains:
    pose_per_s: float  # error to twist
    leash: float  # m or rad: how far a velocity-integrated goal may lead the reference


def follow(axis: Axis, command: AxisCommand, goal: np.ndarray, current: np.ndarray, gains: Gains,
           dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The new goal and this axis's twist (3,).

    POSE: the goal is the target, approached at gain x error capped at the max speed, the velocity
    added as a feed-forward. VELOCITY: the goal moves at the velocity, and the twist is the velocity
    plus gain x the goal's lead over the reference, which undoes drift (the orientation held while
    translating stays put); the lead is kept within the leash, so that a limit or a compliant yield
    that holds the reference back does not wind the goal up. HOLD is a velocity of zero.
    """
    if command.mode == POSE:
        error = axis.difference(command.pose, current)
        return command.pose, command.velocity + clip_norm(gains.pose_per_s * error, command.max_speed)
    velocity = command.velocity if command.mode == VELOCITY else np.zeros(3)
    lead = clip_norm(axis.difference(axis.moved(goal, velocity * dt), current), gains.leash)
    return axis.moved(current, lead), velocity + gains.pose_per_s * lead


def slowed(command: AxisCommand, share: float) -> AxisCommand:
    """``command`` at ``share`` of its speed: a velocity scaled, a pose approached slower (its
    feed-forward and its speed cap scaled)."""
    return AxisCommand(command.mode, command.pose, command.velocity * share, command.max_speed * share)


def axis_commands(target: msgs.servo_target_t) -> tuple[AxisCommand, AxisCommand]:
    """The target's translation and rotation commands, as arrays once."""
    return (AxisCommand(target.translation_mode, np.array(target.position), np.array(target.linear_velocity),
                        target.max_linear_speed),
            AxisCommand(target.rotation_mode, _rotation(target), np.array(target.angular_velocity),
                        target.max_angular_speed))


def _rotation(target: msgs.servo_target_t) -> np.ndarray:
    """The target's orientation; identity when it is not a pose (its quaternion may be all zero)."""
    if target.rotation_mode != POSE:
        return np.eye(3)
    return Rotation.from_quat(target.orientation).as_matrix()
