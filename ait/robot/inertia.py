"""Mass properties of rigid bodies: from uniform solid shapes, moved between frames and combined.

Lets the URDF's inertials and the servo's gravity model come from the same numbers.
"""

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ait.robot.description import Box, Cylinder, Shape

_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True, eq=False)
class Inertial:
    """Mass (kg), centre of mass (3,) m and inertia about it (3, 3) kg m^2, in one frame's axes."""

    mass_kg: float
    com_m: np.ndarray
    inertia_kg_m2: np.ndarray


def transformed(inertial: Inertial, a2b: np.ndarray) -> Inertial:
    """``inertial`` given in frame a, expressed in frame b."""
    rotation = a2b[:3, :3]
    return Inertial(inertial.mass_kg, rotation @ inertial.com_m + a2b[:3, 3],
                    rotation @ inertial.inertia_kg_m2 @ rotation.T)


def combined(parts: Iterable[Inertial]) -> Inertial:
    """One rigid body made of ``parts`` given in the same frame (parallel-axis theorem)."""
    parts = list(parts)
    mass = sum(part.mass_kg for part in parts)
    com = sum(part.mass_kg * part.com_m for part in parts) / mass
    inertia = np.zeros((3, 3))
    for part in parts:
        offset = part.com_m - com
        inertia += part.inertia_kg_m2 + part.mass_kg * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    return Inertial(mass, com, inertia)


def shapes_inertial(mass_kg: float, shapes: Sequence[Shape]) -> Inertial:
    """A body of ``mass_kg`` spread uniformly over ``shapes`` (overlaps counted twice)."""
    solids = [_unit_solid(shape) for shape in shapes]
    density = mass_kg / sum(volume for volume, _ in solids)
    return combined(
        Inertial(density * volume, np.array(shape.center_m), density * volume * unit)
        for shape, (volume, unit) in zip(shapes, solids)
    )


def _unit_solid(shape: Shape) -> tuple[float, np.ndarray]:
    """Volume (m^3) and inertia per kg about the centre (3, 3) of a uniform solid."""
    if isinstance(shape, Box):
        x, y, z = shape.size_m
        return x * y * z, np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) / 12
    if isinstance(shape, Cylinder):
        r, length = shape.radius_m, shape.length_m
        moments = np.full(3, (3 * r * r + length * length) / 12)
        moments[_AXIS_INDEX[shape.axis]] = r * r / 2
        return np.pi * r * r * length, np.diag(moments)
    raise TypeError(f"not a shape: {shape!r}")
