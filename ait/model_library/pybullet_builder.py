"""PyBullet bodies built from object models, for the emulator and the camera's copy of the scene.

One multibody per object: the base from its primitives, one revolute link per hinge. PyBullet puts
a body's base at its centre of mass; :func:`object_pose` and :func:`place` work in the object frame
instead, which is what SIM_TRUTH and SIM_CONTROL carry.
"""

from collections.abc import Sequence

import numpy as np
import pybullet

from ait.model_library.geometry import IDENTITY
from ait.model_library.objects import Box, Cylinder, ObjectModel, Quaternion, Shape, Sphere, Vec3


def spawn(client: int, model: ObjectModel, position_m: Sequence[float],
          orientation: Sequence[float] = IDENTITY) -> int:
    """Builds the object with its frame at the pose (world frame) and returns the body id;
    fixtures are static, and links turn within their hinge limits against the hinge friction."""
    links = model.links
    # A link's frame sits on its hinge axis, parallel to the object frame at zero joint angles.
    frame = {"base": np.zeros(3), **{link.name: np.asarray(link.hinge.origin_m) for link in links}}
    parent_index = {"base": 0, **{link.name: i + 1 for i, link in enumerate(links)}}
    base_collision, base_visual = _shape_arrays(client, model.geometry, frame["base"], model.rgba)
    link_shapes = [_shape_arrays(client, link.geometry, frame[link.name], model.rgba) for link in links]
    body = pybullet.createMultiBody(
        baseMass=0.0 if model.fixed else model.mass_kg,
        baseCollisionShapeIndex=base_collision, baseVisualShapeIndex=base_visual,
        basePosition=position_m, baseOrientation=orientation,
        baseInertialFramePosition=model.center_of_mass_m,
        linkMasses=[link.mass_kg for link in links],
        linkCollisionShapeIndices=[collision for collision, _ in link_shapes],
        linkVisualShapeIndices=[visual for _, visual in link_shapes],
        linkPositions=[frame[link.name] - frame[link.parent] for link in links],
        linkOrientations=[IDENTITY] * len(links),
        linkInertialFramePositions=[np.subtract(link.center_of_mass_m, frame[link.name]) for link in links],
        linkInertialFrameOrientations=[IDENTITY] * len(links),
        linkParentIndices=[parent_index[link.parent] for link in links],
        linkJointTypes=[pybullet.JOINT_REVOLUTE] * len(links),
        linkJointAxis=[link.hinge.axis for link in links],
        physicsClientId=client)
    for index in range(-1, len(links)):
        pybullet.changeDynamics(body, index, lateralFriction=model.friction.lateral,
                                rollingFriction=model.friction.rolling,
                                spinningFriction=model.friction.spinning,
                                restitution=model.restitution, physicsClientId=client)
    for joint, link in enumerate(links):
        pybullet.changeDynamics(body, joint, jointLowerLimit=link.hinge.lower_rad,
                                jointUpperLimit=link.hinge.upper_rad, physicsClientId=client)
        # A velocity motor held at zero with a small force limit is PyBullet's joint friction.
        pybullet.setJointMotorControl2(body, joint, pybullet.VELOCITY_CONTROL, targetVelocity=0.0,
                                       force=link.hinge.friction_n_m, physicsClientId=client)
    return body


def object_pose(client: int, body: int) -> tuple[Vec3, Quaternion]:
    """Where the body's object frame is (world frame)."""
    centre_of_mass = pybullet.getBasePositionAndOrientation(body, physicsClientId=client)
    inertial = pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[3:5]
    return pybullet.multiplyTransforms(*centre_of_mass, *pybullet.invertTransform(*inertial))


def place(client: int, body: int, position_m: Sequence[float],
          orientation: Sequence[float] = IDENTITY) -> None:
    """Puts the body's object frame at the pose, at rest."""
    inertial = pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[3:5]
    centre_of_mass = pybullet.multiplyTransforms(position_m, orientation, *inertial)
    pybullet.resetBasePositionAndOrientation(body, *centre_of_mass, physicsClientId=client)
    pybullet.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=client)


def _shape_arrays(client: int, shapes: Sequence[Shape], frame: np.ndarray,
                  rgba: Sequence[float]) -> tuple[int, int]:
    """Collision and visual shapes of one link's primitives, posed relative to the link's frame."""
    kinds, radii, half_extents, lengths = zip(*map(_primitive, shapes))
    common = dict(shapeTypes=kinds, radii=radii, halfExtents=half_extents, lengths=lengths,
                  physicsClientId=client)
    positions = [np.subtract(shape.position_m, frame) for shape in shapes]
    orientations = [shape.orientation for shape in shapes]
    collision = pybullet.createCollisionShapeArray(collisionFramePositions=positions,
                                                   collisionFrameOrientations=orientations, **common)
    visual = pybullet.createVisualShapeArray(visualFramePositions=positions,
                                             visualFrameOrientations=orientations,
                                             rgbaColors=[rgba] * len(shapes), **common)
    return collision, visual


def _primitive(shape: Shape) -> tuple[int, float, tuple[float, ...], float]:
    """PyBullet's (type, radius, half extents, length) of a primitive."""
    match shape:
        case Box(size_m=size):
            return pybullet.GEOM_BOX, 0.0, tuple(x / 2 for x in size), 0.0
        case Sphere(radius_m=radius):
            return pybullet.GEOM_SPHERE, radius, (0.0, 0.0, 0.0), 0.0
        case Cylinder(radius_m=radius, length_m=length):
            return pybullet.GEOM_CYLINDER, radius, (0.0, 0.0, 0.0), length
