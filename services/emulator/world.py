"""The emulator's physics: the robot and the scene in one PyBullet client.

Everything the emulator service needs from PyBullet goes through here: stepping with joint torques
and hand drives, reading the arm, the hand and the wrist wrench, and changing the scene. A change
that is refused (unknown type, name taken, a pose below the table or inside another body) raises
:class:`SceneError` and leaves the scene as it was.
"""

import os
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pybullet

from ait.model_library import ModelLibraryError, load_object, load_scene
from ait.model_library import pybullet_builder as builder
from ait.robot.description import load_description
from ait.robot.links import INNER_JOINTS, OUTER_JOINTS, SPREAD_JOINTS
from ait.robot.pybullet_robot import PybulletRobot, load_robot
from services.emulator.hand import BarrettHand, Drive, FingerReading
from services.emulator.safety import MotorOutput

GRAVITY_M_S2 = 9.81
PENETRATION_TOLERANCE_M = 0.002  # a new pose may touch other bodies, not sink into them
WORKSPACE_HALF_WIDTH_M = 2.0  # far beyond the arm's reach: surely a mistake


class SceneError(ValueError):
    """A scene change that cannot be made; the message says why."""


@dataclass(frozen=True)
class ArmLimits:
    velocity_rad_s: np.ndarray
    torque_nm: np.ndarray


@dataclass(frozen=True)
class HandReading:
    spread_rad: float
    inner_rad: tuple[float, float, float]
    outer_rad: tuple[float, float, float]
    pad_force_n: tuple[float, float, float, float]  # palm, F1, F2, F3


@dataclass(frozen=True)
class BodyTruth:
    name: str
    type: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    velocity: tuple[float, float, float]
    touching_hand: bool
    touching_table: bool


class _JointReading(NamedTuple):
    q: tuple[float, ...]  # J1..J7
    qd: tuple[float, ...]
    hand: tuple  # getJointStates of the hand joints, spread F1, inner F1..F3, outer F1..F3
    ft: tuple  # getJointState of the F/T sensor's joint


@dataclass
class _Body:
    type: str
    id: int


class World:
    def __init__(self, control_hz: float, substeps: int, gui: bool = False):
        self.description = load_description()
        self.substeps = substeps
        if gui and not os.environ.get("DISPLAY"):
            # PyBullet's GUI exits the whole process when it finds no X server
            raise RuntimeError("gui=true needs a display, and DISPLAY is not set")
        self.client = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
        pybullet.setTimeStep(1.0 / (control_hz * substeps), physicsClientId=self.client)
        pybullet.setGravity(0, 0, -GRAVITY_M_S2, physicsClientId=self.client)
        self.robot: PybulletRobot = load_robot(self.client)
        self.robot.disable_default_motors()
        self._add_rotor_inertia()
        finger = self.description.hand.finger
        for link in (link for links in self.robot.finger_links for link in links):
            pybullet.changeDynamics(self.robot.body, link, contactStiffness=finger.pad_stiffness_n_m,
                                    contactDamping=finger.pad_damping_n_s_m, physicsClientId=self.client)
        pybullet.enableJointForceTorqueSensor(self.robot.body, self.robot.ft_joint, True,
                                              physicsClientId=self.client)
        arm = self.description.arm
        self.robot_limits = ArmLimits(arm.velocity_limits_rad_s, arm.motor_torque_limits_n_m)
        self._tool_links = [self.robot.links[name] for name in _tool_link_names(self.robot)]
        self._tool_masses = np.array([pybullet.getDynamicsInfo(self.robot.body, link, physicsClientId=self.client)[0]
                                      for link in self._tool_links])
        self._tool_mass = float(self._tool_masses.sum())
        self._tool_weight_n = np.array([0.0, 0.0, -GRAVITY_M_S2 * self._tool_mass])
        self._hand_links = frozenset(self._tool_links)
        self._spread = [self.robot.joints[name] for name in SPREAD_JOINTS]
        self._inner = [self.robot.joints[name] for name in INNER_JOINTS]
        self._outer = [self.robot.joints[name] for name in OUTER_JOINTS]
        self._hand_joints = [self._spread[0], *self._inner, *self._outer]  # the order hand readings use
        self._arm_joints = self.robot.arm_joints
        # everything a control step reads of the joints, in one getJointStates: J1..J7, the hand (as
        # _hand_joints), the F/T sensor's joint
        self._read_joints = (*self._arm_joints, *self._hand_joints, self.robot.ft_joint)
        self._joints: _JointReading | None = None  # of the physics as it is; None once it changed
        self._contacts: tuple | None = None  # the robot's contact points, likewise
        self._sensor_in_tool = self._tool_links.index(self.robot.ft_joint)
        self._arm_velocity_motors_off = False  # whether the arm's velocity motors are known to be off
        self._hand_drives_set: dict[int, tuple] = {}  # control mode: (joints, targets, forces) last set
        self._finger_joints = tuple(zip(self._inner, self._outer))
        self._zeros = [0.0] * len(self._arm_joints)
        self._bodies: dict[str, _Body] = {}

    def close(self) -> None:
        pybullet.disconnect(self.client)

    def _add_rotor_inertia(self) -> None:
        """PyBullet has no joint armature: each drive's reflected inertia goes onto its link as a disk
        on the joint axis, the full amount about the axis and half across it, which keeps the link a
        rigid body (PyBullet's inverse dynamics refuses others); across, it adds at most half a
        drive's inertia to the joints before it. The links' principal axes lie along their joint
        axes, so the tensor stays diagonal. Without it the wrist's light modes took every finger
        contact as a kick past their speed limits."""
        for joint, rotor in zip(self.robot.arm_joints, self.description.arm.rotor_inertia_kg_m2):
            axis = np.array(pybullet.getJointInfo(self.robot.body, joint, physicsClientId=self.client)[13])
            inertia = np.array(pybullet.getDynamicsInfo(self.robot.body, joint, physicsClientId=self.client)[2])
            disk = rotor * (1.0 + axis**2) / 2.0
            pybullet.changeDynamics(self.robot.body, joint, localInertiaDiagonal=(inertia + disk).tolist(),
                                    physicsClientId=self.client)

    # --- the robot ------------------------------------------------------------------------------------

    def step(self, motors: MotorOutput, hand: BarrettHand) -> None:
        """One control period: the arm's motors, the hand's drives, ``substeps`` physics steps."""
        body, client, joints = self.robot.body, self.client, self._arm_joints
        # a shorted motor is a velocity motor held at zero with the damping as its strength; an
        # active one has that motor off and applies its torque. Motor settings stay until changed, so
        # an active arm switches its velocity motors off once; torques last one physics step.
        if motors.shorted:
            pybullet.setJointMotorControlArray(body, joints, pybullet.VELOCITY_CONTROL, targetVelocities=self._zeros,
                                               forces=[abs(tau) for tau in motors.torque_nm], physicsClientId=client)
            self._arm_velocity_motors_off = False
        else:
            if not self._arm_velocity_motors_off:
                pybullet.setJointMotorControlArray(body, joints, pybullet.VELOCITY_CONTROL,
                                                   targetVelocities=self._zeros, forces=self._zeros,
                                                   physicsClientId=client)
                self._arm_velocity_motors_off = True
            pybullet.setJointMotorControlArray(body, joints, pybullet.TORQUE_CONTROL,
                                               forces=motors.torque_nm, physicsClientId=client)
        self._drive_hand(hand, self._joint_reading().hand)
        for _ in range(self.substeps):
            pybullet.stepSimulation(physicsClientId=client)
        self._changed()

    def arm_state(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Joint positions (rad) and velocities (rad/s) of J1..J7, as tuples: the same ones until the
        physics changes."""
        reading = self._joint_reading()
        return reading.q, reading.qd

    def hand_state(self) -> HandReading:
        angles = [s[0] for s in self._joint_reading().hand]
        return HandReading(spread_rad=angles[0], inner_rad=tuple(angles[1:4]), outer_rad=tuple(angles[4:7]),
                           pad_force_n=tuple(self._contact_force(links) for links in self._pad_links()))

    def wrist_wrench(self) -> tuple[list[float], list[float]]:
        """Force (N) and torque (N m): what the tool side exerts on the sensor beyond the hand's own
        weight (sensor frame), the reading of an F/T driver that knows the hand's mass and centre of
        mass. As plain floats: for six numbers, cheaper than arrays."""
        reaction = self._joint_reading().ft[2]  # the joint's reaction on the sensor
        weight_force, weight_torque = self._tool_weight_in_sensor_frame()
        return ([-r - w for r, w in zip(reaction[:3], weight_force.tolist())],
                [-r - w for r, w in zip(reaction[3:], weight_torque.tolist())])

    def set_arm(self, q: np.ndarray) -> None:
        self.robot.set_arm_positions(q)
        self._changed()
        self._arm_velocity_motors_off = False  # set them again after a reset, to be sure

    # --- the scene -----------------------------------------------------------------------------------

    def reset(self, scene_name: str, start_pose: str) -> None:
        try:
            scene = load_scene(scene_name)
        except ModelLibraryError as exc:
            raise SceneError(f"cannot load scene {scene_name!r}: {exc}") from None
        self._changed()
        poses = self.description.arm.poses_rad
        pose = start_pose if start_pose in poses else scene.robot_start
        for name in list(self._bodies):
            self.remove(name)
        self.set_arm(poses[pose])
        self._reset_hand()
        for placement in scene.instances:
            self._bodies[placement.name] = _Body(placement.type_name, builder.spawn(
                self.client, load_object(placement.type_name), placement.position_m, placement.orientation))

    def spawn(self, name: str, type_name: str, position: np.ndarray, orientation: np.ndarray) -> None:
        if name in self._bodies:
            raise SceneError(f"an object named {name!r} is already in the scene")
        try:
            model = load_object(type_name)
        except ModelLibraryError as exc:
            raise SceneError(f"unknown object type {type_name!r}: {exc}") from None
        self._check_pose(name, position)
        self._changed()
        body = builder.spawn(self.client, model, position, orientation)
        self._refuse_if_overlapping(name, body,
                                    on_refusal=lambda: pybullet.removeBody(body, physicsClientId=self.client))
        self._bodies[name] = _Body(type_name, body)

    def remove(self, name: str) -> None:
        body = self._body(name)
        self._changed()
        pybullet.removeBody(body.id, physicsClientId=self.client)
        del self._bodies[name]

    def place(self, name: str, position: np.ndarray, orientation: np.ndarray) -> None:
        body = self._body(name)
        self._check_pose(name, position)
        old = builder.object_pose(self.client, body.id)
        self._changed()
        builder.place(self.client, body.id, position, orientation)
        self._refuse_if_overlapping(name, body.id, on_refusal=lambda: builder.place(self.client, body.id, *old))

    def truth(self) -> list[BodyTruth]:
        robot = self.robot.body
        touching_hand = {p[2] for p in self._robot_contacts() if p[2] != robot and p[3] in self._hand_links}
        table = [body.id for body in self._bodies.values() if body.type == "table"]
        touching_table = {other for table_id in table for other in self._touching(table_id, None)}
        out = []
        for name, body in self._bodies.items():
            position, orientation = builder.object_pose(self.client, body.id)
            velocity = pybullet.getBaseVelocity(body.id, physicsClientId=self.client)[0]
            out.append(BodyTruth(name, body.type, tuple(position), tuple(orientation), tuple(velocity),
                                 body.id in touching_hand, body.id in touching_table))
        return out

    # --- internals -------------------------------------------------------------------------------------

    def _body(self, name: str) -> _Body:
        try:
            return self._bodies[name]
        except KeyError:
            known = ", ".join(sorted(self._bodies)) or "none"
            raise SceneError(f"no object named {name!r} in the scene (objects: {known})") from None

    def _check_pose(self, name: str, position: np.ndarray) -> None:
        if np.any(np.abs(position[:2]) > WORKSPACE_HALF_WIDTH_M) or not -0.5 < position[2] < 2.0:
            raise SceneError(f"{name}: position {np.round(position, 3).tolist()} is far outside the workspace")

    def _refuse_if_overlapping(self, name: str, body: int, on_refusal) -> None:
        """A body may rest on others, not sink into them; the refusal undoes the change first."""
        for other in [*(b.id for b in self._bodies.values() if b.id != body), self.robot.body]:
            points = pybullet.getClosestPoints(body, other, 0.0, physicsClientId=self.client)
            deepest = min((p[8] for p in points), default=0.0)
            if deepest < -PENETRATION_TOLERANCE_M:
                on_refusal()
                raise SceneError(f"{name}: the pose puts it {-deepest * 1000:.0f} mm inside "
                                 f"{self._name_of(other)}")

    def _name_of(self, body: int) -> str:
        if body == self.robot.body:
            return "the robot"
        return next(name for name, b in self._bodies.items() if b.id == body)

    def _touching(self, body: int, links) -> set[int]:
        """Bodies in contact with ``body`` (with its ``links`` only, when given)."""
        return {p[2] for p in pybullet.getContactPoints(bodyA=body, physicsClientId=self.client)
                if p[2] != body and (links is None or p[3] in links)}

    def _pad_links(self):
        return [(self.robot.palm_link,), *self.robot.finger_links]

    def _contact_force(self, links) -> float:
        """Normal force (N) that bodies other than the robot press on these links with."""
        robot, contacts = self.robot.body, self._robot_contacts()
        return float(sum(p[9] for link in links for p in contacts if p[3] == link and p[2] != robot))

    def _robot_contacts(self) -> tuple:
        """The robot's contact points (PyBullet's, the robot as body A), queried once per physics
        state: HAND_STATE and SIM_TRUTH share them."""
        if self._contacts is None:
            self._contacts = pybullet.getContactPoints(bodyA=self.robot.body, physicsClientId=self.client)
        return self._contacts

    def _changed(self) -> None:
        """The physics moved on (a step) or was changed (a reset, an object spawned, removed, placed):
        what was read of it is read again."""
        self._joints = self._contacts = None

    def _joint_reading(self) -> "_JointReading":
        """The joints as the physics has them, read once after each step or change."""
        if self._joints is None:
            states = pybullet.getJointStates(self.robot.body, self._read_joints, physicsClientId=self.client)
            q, qd = zip(*(state[:2] for state in states[:7]))
            self._joints = _JointReading(q, qd, states[7:14], states[14])
        return self._joints

    def _drive_hand(self, hand: BarrettHand, states) -> None:
        """The hand's drives from its joint states (in _hand_joints order): one call per kind of drive,
        none when that kind's drives are those already set (motor settings stay until changed)."""
        velocity, position = ([], [], []), ([], [], [])
        for finger in range(3):
            inner, outer = states[1 + finger], states[4 + finger]
            drives = hand.finger_drives(finger, FingerReading(inner[0], outer[0], abs(inner[3])))
            for joint, drive in zip(self._finger_joints[finger], drives):
                joints, targets, forces = velocity if drive.kind is Drive.VELOCITY else position
                joints.append(joint)
                targets.append(drive.target)
                forces.append(drive.max_torque_nm)
        spread = hand.spread_drive(states[0][0])
        joints, targets, forces = velocity if spread.kind is Drive.VELOCITY else position
        for joint in self._spread:
            joints.append(joint)
            targets.append(spread.target)
            forces.append(spread.max_torque_nm)
        for drives, mode, target in ((velocity, pybullet.VELOCITY_CONTROL, "targetVelocities"),
                                     (position, pybullet.POSITION_CONTROL, "targetPositions")):
            if drives[0] and self._hand_drives_set.get(mode) != drives:
                pybullet.setJointMotorControlArray(self.robot.body, drives[0], mode, forces=drives[2],
                                                   physicsClientId=self.client, **{target: drives[1]})
                self._hand_drives_set[mode] = drives

    def _reset_hand(self) -> None:
        for joint in (*self._spread, *self._inner, *self._outer):
            pybullet.resetJointState(self.robot.body, joint, 0.0, 0.0, physicsClientId=self.client)
        self._changed()
        self._hand_drives_set.clear()  # set them all again after a reset, to be sure

    def _tool_weight_in_sensor_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """The static wrench the tool's own weight puts on the sensor, about the sensor origin:
        its whole mass at its centre of mass."""
        states = pybullet.getLinkStates(self.robot.body, self._tool_links, computeForwardKinematics=True,
                                        physicsClientId=self.client)
        sensor = states[self._sensor_in_tool]
        # the sums stay numpy's (BLAS's order of adding); the rest is on plain floats
        x, y, _ = (self._tool_masses @ np.array([state[0] for state in states])).tolist()
        lever_x, lever_y = x / self._tool_mass - sensor[4][0], y / self._tool_mass - sensor[4][1]
        weight = self._tool_weight_n[2]
        torque = np.array([lever_y * weight, -lever_x * weight, 0.0])  # lever x weight, weight along z
        to_sensor = _rotation(sensor[5]).T
        return to_sensor @ self._tool_weight_n, to_sensor @ torque


def _tool_link_names(robot: PybulletRobot) -> list[str]:
    """The sensor and every link beyond it: the tool side of the wrist."""
    infos = [pybullet.getJointInfo(robot.body, i, physicsClientId=robot.client)
             for i in range(pybullet.getNumJoints(robot.body, physicsClientId=robot.client))]
    parent = {info[12].decode(): info[16] for info in infos}
    name_of = {info[0]: info[12].decode() for info in infos}
    sensor = robot.ft_joint

    def beyond_sensor(index: int) -> bool:
        while index != -1:
            if index == sensor:
                return True
            index = parent[name_of[index]]
        return False

    return [name for index, name in name_of.items() if beyond_sensor(index)]


def _rotation(quaternion) -> np.ndarray:
    return np.array(pybullet.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
