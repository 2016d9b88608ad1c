"""Scenes: the objects an experiment starts with and where, read from ``scenes/NAME.yaml``.

A scene usually extends another (every one builds on ``empty``, the bare table); its instances add
to the base's, and an instance of the same name replaces the base's.
"""

import functools
from dataclasses import dataclass
from pathlib import Path

from ait.model_library.fields import Fields
from ait.model_library.files import library_folder, names, read_document
from ait.model_library.geometry import rest_height
from ait.model_library.objects import Quaternion, Vec3, load_object, lookup, object_types

ROBOT_START_POSES = ("home", "neutral")  # named poses of the robot description


@dataclass(frozen=True)
class Placement:
    """One object of a scene, posed in the world frame by its object frame."""

    name: str  # unique in the scene: SIM_TRUTH and TASK call the object by it
    type_name: str
    position_m: Vec3
    orientation: Quaternion


@dataclass(frozen=True)
class Scene:
    """The objects an experiment starts with, and the robot's start pose."""

    name: str
    robot_start: str  # one of ROBOT_START_POSES
    instances: tuple[Placement, ...]

    def placement(self, name: str) -> Placement:
        return lookup(self.instances, "name", name, f"scene {self.name}")


def scene_names(library: str | Path | None = None) -> tuple[str, ...]:
    return names(library_folder(library), "scenes")


def load_scene(name: str, library: str | Path | None = None) -> Scene:
    """The validated scene, its object types loaded and checked too."""
    return _load_scene(library_folder(library), name)


@functools.cache
def _load_scene(folder: Path, name: str) -> Scene:
    fields = Fields.of(read_document(folder, "scenes", name))
    scene = Scene(name=name, robot_start=fields.choice("robot_start", ROBOT_START_POSES),
                  instances=_instances(folder, fields.records("instances", min_count=1)))
    fields.refuse_unknown()
    return scene


def _instances(folder: Path, records: list[Fields]) -> tuple[Placement, ...]:
    placements: list[Placement] = []
    for record in records:
        name = record.text("name")
        if any(placement.name == name for placement in placements):
            raise record.error("name", f"{name!r} names two instances of the scene")
        type_name = record.choice("type", object_types(folder))
        orientation = record.quaternion("orientation", default=[0, 0, 0, 1])
        placements.append(Placement(name, type_name, _position(record, folder, type_name, orientation),
                                    orientation))
    return tuple(placements)


def _position(record: Fields, folder: Path, type_name: str, orientation: Quaternion) -> Vec3:
    """``on_table_m: [x, y]`` stands the object on the table top (z = 0); ``position_m``, anywhere."""
    if "on_table_m" not in record:
        return record.vector("position_m", 3)
    if "position_m" in record:
        raise record.error("position_m", "give either position_m or on_table_m, not both")
    x, y = record.vector("on_table_m", 2)
    return x, y, rest_height(load_object(type_name, folder), orientation)
