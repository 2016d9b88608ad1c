"""The camera's copy of the scene: the robot and the objects in a PyBullet client of its own, posed
from the latest readings and rendered with the tiny renderer.

The copy never simulates: before each frame the joints and the objects are put where the readings
say they are, so it shows what is, not what physics of its own would make of it. It takes plain
arrays and tuples, so it can be driven and tested without the bus. An object with several links
(a door) shows its links at zero angles: SIM_TRUTH carries only the object frame.

Rendering costs in proportion to what covers the picture, and most of it stands still (the table
takes a third of a frame, the robot's base another): the base and the objects that did not move
since the last frame are drawn once into a background, kept while they stay where they are, and
each frame draws only the arm and what moves, over it, pixel by pixel by depth. With no shadows a
surface's shade depends on nothing else in the scene, so the picture is the one drawing everything
at once would give. An object at rest still creeps by nanometres in the emulator's physics: one
that moved by less than ``STILL_TOLERANCE`` (10 um) is shown where it was drawn.

What moves is drawn only in the part of the picture it can cover (its bounding boxes projected),
since the tiny renderer's clearing and copying of its buffers cost as much as their pixels (3 ms at
320x240). Drawn in that window, a pixel's depth may differ from the whole picture's by a few
micrometres and its colour by one level in a few pixels: the same rasterisation in other rounding.
"""

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
import pybullet

from ait.model_library import ModelLibraryError, load_object
from ait.model_library import pybullet_builder as builder
from ait.pinhole import Intrinsics
from ait.robot.links import INNER_JOINTS, OUTER_JOINTS, SPREAD_JOINTS
from ait.robot.pybullet_robot import load_robot
from services.camera.optics import depth_from_buffer, image_window, opengl_projection_matrix, opengl_view_matrix

# m, and per quaternion component (2e-5 rad): an object that has moved less since it was drawn is
# still, and shown where it was. Objects at rest on the table creep by nanometres for as long as the
# emulator runs; 10 um is under a hundredth of a pixel (2 mm at the table at 640x480) and of a depth
# unit (1 mm).
STILL_TOLERANCE = 1e-5
# px: kept around the projected bounding boxes of what moves; in random poses of the arm its pixels
# come up to the boxes' projection (at 320x240), never past it
WINDOW_MARGIN_PX = 2


class ObjectPose(NamedTuple):
    """One object as SIM_TRUTH reports it: its type and its object frame in the world frame."""

    name: str
    type: str
    position_m: Sequence[float]
    orientation: Sequence[float]  # unit quaternion (x, y, z, w)


@dataclass(frozen=True)
class HandAngles:
    spread_rad: float
    inner_rad: Sequence[float]  # F1, F2, F3
    outer_rad: Sequence[float]


OPEN_HAND = HandAngles(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


@dataclass(frozen=True)
class Refusal:
    """An object the copy cannot build; it stays out of the picture while its type stays the same."""

    name: str
    type: str
    reason: str


@dataclass(frozen=True)
class Picture:
    depth_m: np.ndarray  # (height, width), along the optical axis; 0 where nothing is in view
    rgb: np.ndarray  # (height, width, 3) uint8


@dataclass(frozen=True)
class _Body:
    type: str
    id: int


@dataclass(frozen=True)
class _Drawing:
    buffer: np.ndarray  # (height, width) OpenGL depth buffer: 1.0 at the far plane
    depth_m: np.ndarray  # (height, width), as a Picture has it
    rgba: np.ndarray  # (height, width) uint32: a pixel's four bytes in one, to composite them at once


class Mirror:
    """The scene as one fixed camera sees it. ``bodies`` holds the objects shown by name,
    ``refused`` the type of each object that cannot be shown."""

    def __init__(self, intrinsics: Intrinsics, camera2world: np.ndarray, near_m: float, far_m: float):
        self.intrinsics = intrinsics
        self.near_m, self.far_m = near_m, far_m
        self._world2camera = np.linalg.inv(camera2world)
        self._view_matrix = opengl_view_matrix(camera2world)
        self.client = pybullet.connect(pybullet.DIRECT)
        self.robot = load_robot(self.client)
        hand = (*SPREAD_JOINTS, *INNER_JOINTS, *OUTER_JOINTS)
        self._joints = (*self.robot.arm_joints, *(self.robot.joints[name] for name in hand))
        self.bodies: dict[str, _Body] = {}
        self.refused: dict[str, str] = {}
        robot_shapes = _visual_shapes(self.client, self.robot.body)
        self._robot_base = [shape for shape in robot_shapes if shape.link == -1]  # it never moves
        self._arm = [shape for shape in robot_shapes if shape.link != -1]
        self._shapes: dict[int, list[_Shape]] = {}  # each object's, by body
        self._poses: dict[str, tuple] = {}  # where each object is drawn
        self._still: set[str] = set()  # objects still within STILL_TOLERANCE of it
        self._background: tuple[tuple, _Drawing] | None = None  # (the still objects' poses, the drawing)

    def close(self) -> None:
        pybullet.disconnect(self.client)

    def pose_robot(self, arm_rad: Sequence[float], hand: HandAngles) -> None:
        """Puts J1..J7 and the fingers at the measured angles (F1 and F2 share the spread)."""
        angles = (*arm_rad, hand.spread_rad, hand.spread_rad, *hand.inner_rad, *hand.outer_rad)
        for joint, angle in zip(self._joints, angles, strict=True):
            pybullet.resetJointState(self.robot.body, joint, float(angle), 0.0, physicsClientId=self.client)

    def pose_objects(self, objects: Iterable[ObjectPose]) -> list[Refusal]:
        """Makes the copy's objects those reported, at their poses: builds new ones by type, removes
        those no longer reported (or reported with another type). Returns the objects newly refused."""
        reported = {obj.name: obj for obj in objects}
        for name, body in list(self.bodies.items()):
            if name not in reported or reported[name].type != body.type:
                pybullet.removeBody(body.id, physicsClientId=self.client)
                del self.bodies[name], self._poses[name], self._shapes[body.id]
        self.refused = {name: type_name for name, type_name in self.refused.items()
                        if name in reported and reported[name].type == type_name}
        self._still = set()
        refusals = []
        for obj in reported.values():
            pose = (tuple(obj.position_m), tuple(obj.orientation))
            if obj.name in self.bodies:
                if _near(pose, self._poses[obj.name]):
                    self._still.add(obj.name)
                    continue  # it stays where it was drawn
                builder.place(self.client, self.bodies[obj.name].id, obj.position_m, obj.orientation)
            elif obj.name not in self.refused and (refusal := self._build(obj)):
                refusals.append(refusal)
            if obj.name in self.bodies:
                self._poses[obj.name] = pose
        return refusals

    def _build(self, obj: ObjectPose) -> Refusal | None:
        """Builds a newly reported object, or refuses it once when its type is unknown."""
        try:
            model = load_object(obj.type)
        except ModelLibraryError as exc:
            self.refused[obj.name] = obj.type
            return Refusal(obj.name, obj.type, str(exc))
        body = builder.spawn(self.client, model, obj.position_m, obj.orientation)
        self.bodies[obj.name] = _Body(obj.type, body)
        self._shapes[body] = _visual_shapes(self.client, body)
        return None

    def render(self) -> Picture:
        """What the camera sees; where nothing was drawn (the far plane) the depth is 0, as from a
        sensor that gets no return."""
        still = sorted(self._still)
        moving = self._arm + [shape for name, body in self.bodies.items() if name not in self._still
                              for shape in self._shapes[body.id]]
        background = self._robot_base + [shape for name in still for shape in self._shapes[self.bodies[name].id]]
        shows = tuple((name, self._poses[name]) for name in still)
        if self._background is None or self._background[0] != shows:
            whole = (slice(0, self.intrinsics.height), slice(0, self.intrinsics.width))
            self._background = (shows, self._draw(moving, whole))
        behind = self._background[1]
        depth_m, rgba = behind.depth_m.copy(), behind.rgba.copy()
        if window := self._window(moving):
            front = self._draw(background, window)
            nearer = front.buffer < behind.buffer[window]
            np.copyto(depth_m[window], front.depth_m, where=nearer)
            np.copyto(rgba[window], front.rgba, where=nearer)
        return Picture(depth_m, _rgb(rgba))

    def _window(self, shapes: Sequence["_Shape"]) -> tuple[slice, slice] | None:
        """The part of the picture the shapes can cover: within their links' bounding boxes, which
        hold what is drawn because the copy's bodies are seen as they collide (the same primitives)."""
        links = {(shape.body, shape.link) for shape in shapes}
        boxes = [pybullet.getAABB(body, link, physicsClientId=self.client) for body, link in links]
        return image_window(np.array(boxes), self._world2camera, self.intrinsics, WINDOW_MARGIN_PX)

    def _draw(self, hidden: Sequence["_Shape"], window: tuple[slice, slice]) -> _Drawing:
        """The ``window`` (rows, columns) of the picture drawn without the ``hidden`` shapes (made
        transparent for the drawing: the tiny renderer skips them)."""
        rows, cols = window
        k = self.intrinsics
        part = replace(k, width=cols.stop - cols.start, height=rows.stop - rows.start,
                       cx=k.cx - cols.start, cy=k.cy - rows.start)
        for shape in hidden:
            shape.recolour(self.client, (*shape.rgba[:3], 0.0))
        _, _, rgba, buffer, _ = pybullet.getCameraImage(
            part.width, part.height, self._view_matrix, opengl_projection_matrix(part, self.near_m, self.far_m),
            renderer=pybullet.ER_TINY_RENDERER, flags=pybullet.ER_NO_SEGMENTATION_MASK, physicsClientId=self.client)
        for shape in hidden:
            shape.recolour(self.client, shape.rgba)
        buffer = np.reshape(buffer, (part.height, part.width))
        in_view = buffer < 1.0  # the far plane, where the buffer was cleared: nothing there
        depth_m = np.where(in_view, depth_from_buffer(buffer, self.near_m, self.far_m), 0.0)
        pixels = np.asarray(rgba, np.uint8).reshape(-1).view(np.uint32)  # each pixel's R, G, B, A in one
        return _Drawing(buffer, depth_m, pixels.reshape(part.height, part.width))


def _rgb(rgba: np.ndarray) -> np.ndarray:
    """The (height, width, 3) uint8 colours of uint32 RGBA pixels, copied channel by channel: numpy
    copies the first three bytes of every four several times slower in one go."""
    channels = rgba[..., None].view(np.uint8)
    rgb = np.empty((*rgba.shape, 3), np.uint8)
    for channel in range(3):
        rgb[..., channel] = channels[..., channel]
    return rgb


def _near(pose: tuple, drawn: tuple) -> bool:
    """Whether an object is within ``STILL_TOLERANCE`` of the pose it is drawn at."""
    return all(abs(a - b) <= STILL_TOLERANCE for part, drawn_part in zip(pose, drawn) for a, b in zip(part, drawn_part))


class _Shape(NamedTuple):
    """One visual shape of a body, and its colour."""

    body: int
    link: int  # -1: the base
    index: int  # among the link's shapes
    rgba: tuple[float, float, float, float]

    def recolour(self, client: int, rgba: Sequence[float]) -> None:
        pybullet.changeVisualShape(self.body, self.link, self.index, rgbaColor=rgba, physicsClientId=client)


def _visual_shapes(client: int, body: int) -> list[_Shape]:
    shapes, per_link = [], {}
    for data in pybullet.getVisualShapeData(body, physicsClientId=client):
        link = data[1]
        per_link[link] = per_link.get(link, -1) + 1
        shapes.append(_Shape(body, link, per_link[link], tuple(data[7])))
    return shapes
