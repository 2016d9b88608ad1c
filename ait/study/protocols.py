"""The paper's three protocols as the study composes them: which scene, which objects by default,
and what the rig is told about the scene beyond what the experimenter does (the release area).
"""

from dataclasses import dataclass

import numpy as np

ARAT_OBJECTS = ("cube_100mm", "cube_75mm", "cube_50mm", "cube_25mm", "ball_75mm")
RELEASE_AREA_HEIGHT_M = 0.3  # above the platform's top: where the assistance steadies the hand to release


@dataclass(frozen=True)
class Protocol:
    name: str
    objects: tuple[str, ...]  # scene instance names, the default of --objects
    scene_name: str  # the scene, or with scene_per_object its prefix: arat_cube_50mm
    scene_per_object: bool = False
    release_platform: str = ""  # scene instance over which the assistance helps to release

    def scene(self, obj: str) -> str:
        return f"{self.scene_name}_{obj}" if self.scene_per_object else self.scene_name


PROTOCOLS = {
    "arat": Protocol("arat", ARAT_OBJECTS, "arat", scene_per_object=True, release_platform="platform"),
    "box_and_blocks": Protocol("box_and_blocks", ("block",), "box_and_blocks"),
    "multi_object": Protocol("multi_object", ("block_yellow", "block_wood"), "multi_object"),
}


def release_area_m(protocol: Protocol, obj: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """World box (lower, upper corner) above the protocol's release platform; both corners zero
    (assist's "none") without one."""
    from ait.model_library import geometry, objects, scenes  # here: `ait --help` lists PROTOCOLS without scipy

    if not protocol.release_platform:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    placement = scenes.load_scene(protocol.scene(obj)).placement(protocol.release_platform)
    low, high = geometry.bounding_box(objects.load_object(placement.type_name), placement.orientation)
    low, high = np.add(placement.position_m, low), np.add(placement.position_m, high)
    return (float(low[0]), float(low[1]), float(high[2])), (float(high[0]), float(high[1]),
                                                            float(high[2] + RELEASE_AREA_HEIGHT_M))
