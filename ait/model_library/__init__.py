"""The model library: object types and scenes, read from data files and validated on load.

Loads are cached (each file is read once per process). ``ait.model_library.pybullet_builder``
builds the objects in PyBullet; it is imported on its own, so that services without a simulator do
not load PyBullet.
"""

from ait.model_library.fields import ModelLibraryError
from ait.model_library.files import LIBRARY_ENV_VAR, library_folder
from ait.model_library.geometry import IDENTITY, all_shapes, bounding_box, rest_height
from ait.model_library.objects import (
    Affordances,
    Box,
    CaptureCone,
    ComplianceProfile,
    Cylinder,
    Fill,
    Friction,
    Grasp,
    Hinge,
    Link,
    ObjectModel,
    Pour,
    Preshape,
    Quaternion,
    Shape,
    Sphere,
    Symmetry,
    Vec3,
    load_object,
    object_types,
)
from ait.model_library.scenes import ROBOT_START_POSES, Placement, Scene, load_scene, scene_names

__all__ = [
    "IDENTITY", "LIBRARY_ENV_VAR", "ROBOT_START_POSES",
    "Affordances", "Box", "CaptureCone", "ComplianceProfile", "Cylinder", "Fill", "Friction", "Grasp",
    "Hinge", "Link", "ModelLibraryError", "ObjectModel", "Placement", "Pour", "Preshape", "Quaternion",
    "Scene", "Shape", "Sphere", "Symmetry", "Vec3",
    "all_shapes", "bounding_box", "library_folder", "load_object", "load_scene", "object_types",
    "rest_height", "scene_names",
]
