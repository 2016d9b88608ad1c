"""The WAM + BarrettHand URDF in a PyBullet client: loading, joint and link indices, arm state.

Small on purpose: control (torques, finger coupling, the F/T reading) belongs to the emulator. The
URDF is loaded with its own inertials and without merging fixed links (``ft_sensor_joint`` stays a
joint for the wrist wrench). Self-collision is on only between links that are not ancestor and
descendant, which leaves finger against finger: the fingers never collide with the palm or the arm,
and the arm (whose primitive shapes overlap at the joints) never with itself.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet

from ait.robot.links import ARM_JOINTS, FINGER_LINKS, FT_JOINT, GRASP_LINK, HAND_JOINTS, PALM_LINK
from ait.robot.urdf import DEFAULT_URDF_PATH

LOAD_FLAGS = (pybullet.URDF_USE_INERTIA_FROM_FILE | pybullet.URDF_USE_SELF_COLLISION
              | pybullet.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS)


@dataclass(frozen=True)
class PybulletRobot:
    """The robot's body in one PyBullet client, with its joint and link indices by name."""

    client: int
    body: int
    joints: dict[str, int]  # every joint by name (PyBullet's joint index = its child link's index)
    links: dict[str, int]  # every link but the base by name

    @property
    def arm_joints(self) -> tuple[int, ...]:
        """J1..J7."""
        return tuple(self.joints[name] for name in ARM_JOINTS)

    @property
    def ft_joint(self) -> int:
        return self.joints[FT_JOINT]

    @property
    def hand_joints(self) -> tuple[int, ...]:
        """In the order of ``ait.robot.links.HAND_JOINTS``: spread F1, F2, then inner, outer of F1..F3."""
        return tuple(self.joints[name] for name in HAND_JOINTS)

    @property
    def palm_link(self) -> int:
        return self.links[PALM_LINK]

    @property
    def finger_links(self) -> tuple[tuple[int, int], ...]:
        """(inner, outer) of F1, F2, F3."""
        return tuple((self.links[inner], self.links[outer]) for inner, outer in FINGER_LINKS)

    @property
    def grasp_link(self) -> int:
        return self.links[GRASP_LINK]

    def disable_default_motors(self) -> None:
        """Switches off PyBullet's velocity motors on every movable joint, which torque control needs."""
        movable = self.arm_joints + self.hand_joints
        pybullet.setJointMotorControlArray(self.body, movable, pybullet.VELOCITY_CONTROL,
                                           forces=[0.0] * len(movable), physicsClientId=self.client)

    def set_arm_positions(self, q) -> None:
        """Teleports J1..J7 to ``q`` (rad), at rest."""
        for joint, angle in zip(self.arm_joints, q, strict=True):
            pybullet.resetJointState(self.body, joint, float(angle), 0.0, physicsClientId=self.client)

    def read_arm(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions (7,) rad and velocities (7,) rad/s of J1..J7."""
        states = pybullet.getJointStates(self.body, self.arm_joints, physicsClientId=self.client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])


def load_robot(client: int, urdf_path: str | Path = DEFAULT_URDF_PATH) -> PybulletRobot:
    """Loads the robot into ``client`` with its base frame (the WAM base plate) at the world origin."""
    body = pybullet.loadURDF(str(urdf_path), useFixedBase=True, flags=LOAD_FLAGS, physicsClientId=client)
    infos = [pybullet.getJointInfo(body, index, physicsClientId=client)
             for index in range(pybullet.getNumJoints(body, physicsClientId=client))]
    return PybulletRobot(
        client=client,
        body=body,
        joints={info[1].decode(): info[0] for info in infos},
        links={info[12].decode(): info[0] for info in infos},
    )
