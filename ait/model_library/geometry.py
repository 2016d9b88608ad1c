"""How much room an object takes and how high it stands, worked out from its primitives.

Plain numpy, so that services without a simulator (the trials, perception) place and measure
objects exactly as the emulator does.
"""

from collections.abc import Iterator

import numpy as np
from scipy.spatial.transform import Rotation

from ait.model_library.objects import Box, Cylinder, ObjectModel, Quaternion, Shape, Sphere

IDENTITY: Quaternion = (0.0, 0.0, 0.0, 1.0)


def all_shapes(model: ObjectModel) -> Iterator[Shape]:
    """The base's shapes and every link's, with the joints at zero."""
    yield from model.geometry
    for link in model.links:
        yield from link.geometry


def bounding_box(model: ObjectModel, orientation: Quaternion = IDENTITY) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners of the object's axis-aligned box about its frame origin: in the
    object frame, or in world axes once the object is turned by ``orientation``."""
    turn = Rotation.from_quat(orientation)
    corners = [_shape_box(shape, turn) for shape in all_shapes(model)]
    return np.min([low for low, _ in corners], axis=0), np.max([high for _, high in corners], axis=0)


def rest_height(model: ObjectModel, orientation: Quaternion = IDENTITY) -> float:
    """How far above a surface the object frame sits when the object rests on it, so turned."""
    return float(-bounding_box(model, orientation)[0][2])


def _shape_box(shape: Shape, turn: Rotation) -> tuple[np.ndarray, np.ndarray]:
    rotation = (turn * Rotation.from_quat(shape.orientation)).as_matrix()  # columns: the shape's axes
    match shape:
        case Box(size_m=size):
            half = np.abs(rotation) @ (np.asarray(size) / 2)
        case Sphere(radius_m=radius):
            half = np.full(3, radius)
        case Cylinder(radius_m=radius, length_m=length):
            axis = rotation[:, 2]
            half = np.abs(axis) * length / 2 + radius * np.sqrt(np.clip(1 - axis**2, 0, 1))
    centre = turn.apply(shape.position_m)
    return centre - half, centre + half
