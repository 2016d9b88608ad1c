"""Object types: what the emulator builds, perception looks for and the assist grasps.

One file per type, ``objects/NAME.yaml``, NAME being the type name; the format is described in
``model_library/README.md``. Every length is in metres and every pose is in the object frame, whose
origin is the centre of the object's bounding box as it rests upright, with every joint at zero.
"""

import functools
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ait.model_library.fields import FRACTION, NON_NEGATIVE, POSITIVE, UNIT_TOLERANCE, Fields, Interval
from ait.model_library.files import library_folder, names, read_document
from ait.validation import INNER_LINK_MAX_RAD, SPREAD_MAX_RAD

Vec3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]  # (x, y, z, w)

# Ranges the hand and the assist can work with.
_INNER_LINK = Interval(0.0, INNER_LINK_MAX_RAD)
_SPREAD = Interval(0.0, SPREAD_MAX_RAD)
_CONE_HALF_ANGLE = Interval(0.0, math.pi / 2, open_low=True, open_high=True)  # neither a line nor flat
_POUR_TILT = Interval(0.0, math.pi, open_low=True, open_high=True)


@dataclass(frozen=True)
class Shape:
    """A primitive of an object's geometry; the builder, the camera and perception's templates all
    make the object from these, so they agree on its shape."""

    position_m: Vec3
    orientation: Quaternion


@dataclass(frozen=True)
class Box(Shape):
    size_m: Vec3  # full edge lengths along the box's axes


@dataclass(frozen=True)
class Sphere(Shape):
    radius_m: float


@dataclass(frozen=True)
class Cylinder(Shape):
    radius_m: float
    length_m: float  # along the cylinder's z axis


@dataclass(frozen=True)
class Friction:
    """PyBullet's coefficients; a contact multiplies those of its two bodies."""

    lateral: float
    rolling: float
    spinning: float


@dataclass(frozen=True)
class Symmetry:
    """The turns under which the object looks the same: perception cannot tell them apart."""

    yaw_period_rad: float  # about the object's z axis, 2 pi / n; 0: any yaw (a can)
    any_face_up: bool  # looks the same resting on any face (a cube, a ball)


@dataclass(frozen=True)
class CaptureCone:
    """The capture envelope: a truncated cone on the approach axis, ``radius_m`` wide at the grasp
    pose and widening by ``half_angle_rad`` toward the launch point."""

    half_angle_rad: float  # in (0, pi/2)
    radius_m: float


@dataclass(frozen=True)
class Preshape:
    """BarrettHand finger positions the assist sets on entering the capture envelope."""

    f1_rad: float  # inner-link angles: 0 open .. 2.443
    f2_rad: float
    f3_rad: float
    spread_rad: float  # 0: F1 beside F2, both facing F3; pi/2: F1 facing F2; pi: both beside F3


@dataclass(frozen=True)
class Grasp:
    """A grasp pose and the way in to it; the grasp frame's z axis points out of the palm."""

    name: str
    link: str  # "base", or the link the grasp moves with (the door's lever)
    position_m: Vec3  # grasp-frame origin
    orientation: Quaternion  # grasp frame to object frame
    approach: Vec3  # unit: the way the hand moves in, the grasp frame's z axis
    launch_distance_m: float  # from the grasp pose back along the approach to the launch point
    cone: CaptureCone
    preshape: Preshape
    squeeze: float  # 0..1, fraction of the hand's effort that holds the object
    # F1 and F2 close on each other and the thumb stays at its preshape: an object smaller than the
    # gap between F1 and F2 side by side slips between them when they close against the thumb
    pinch: bool
    tolerance_m: float = math.inf  # the hand closed this far off the grasp pose still holds the object

    @property
    def still_fingers(self) -> tuple[bool, bool, bool]:
        """F1, F2, F3: the fingers that closing and squeezing leave at the preshape."""
        return False, False, self.pinch

    @property
    def launch_point_m(self) -> Vec3:
        return _floats(np.subtract(self.position_m, np.multiply(self.launch_distance_m, self.approach)))


@dataclass(frozen=True)
class Hinge:
    """A revolute joint; the assist also projects the user's commands on its arc."""

    origin_m: Vec3  # a point on the axis
    axis: Vec3  # unit; positive turns open
    lower_rad: float
    upper_rad: float
    friction_n_m: float  # resists any turn, so parts stay where they are left


@dataclass(frozen=True)
class Link:
    """A moving part of an articulated object (the door's panel and lever)."""

    name: str
    parent: str  # "base" or an earlier link
    hinge: Hinge
    mass_kg: float
    center_of_mass_m: Vec3
    geometry: tuple[Shape, ...]


@dataclass(frozen=True)
class Pour:
    """Where a held container starts pouring, relative to the opening it pours into, and how far
    it tilts; the assist guides the hand there and turns the user's motion into the tilt."""

    position_m: Vec3  # object-frame origin from the centre of the receiver's opening, world axes
    orientation: Quaternion  # object frame to world axes at the start (upright: identity)
    tilt_axis: Vec3  # unit, object frame, through its origin
    tilt_angle_rad: float  # tilted this far, it is empty


@dataclass(frozen=True)
class Fill:
    """The opening of a container that can be poured into."""

    opening_m: Vec3  # centre of the opening
    radius_m: float


@dataclass(frozen=True)
class Affordances:
    pour: Pour | None = None
    fill: Fill | None = None


@dataclass(frozen=True)
class ComplianceProfile:
    """The servo's wrist-compliance thresholds for one task (free motion, grasp, lever, pour)."""

    task: str
    reference_force_n: Vec3  # world frame: what the hand is meant to push with, beyond the load
    deadband_n: float  # force errors below this are not yielded to
    gain_scale: float  # times the servo's compliance gain: above 1 yields more


@dataclass(frozen=True)
class ObjectModel:
    """An object type; frozen, since every reader of the cache shares the one instance."""

    type_name: str
    description: str
    geometry: tuple[Shape, ...]  # of the base: the whole object unless it has links
    mass_kg: float  # of the base; fixtures are built static whatever their mass
    center_of_mass_m: Vec3
    friction: Friction
    restitution: float
    rgba: tuple[float, float, float, float]
    fixed: bool  # a fixture: table, platform, partition, door frame
    symmetry: Symmetry
    grasps: tuple[Grasp, ...]
    links: tuple[Link, ...]
    affordances: Affordances
    compliance: tuple[ComplianceProfile, ...]

    def grasp(self, name: str) -> Grasp:
        return lookup(self.grasps, "name", name, self.type_name)

    def profile(self, task: str) -> ComplianceProfile:
        return lookup(self.compliance, "task", task, self.type_name)


def lookup(items: tuple, attribute: str, wanted: str, owner: str):
    """The item whose ``attribute`` is ``wanted``; a KeyError lists the ones there are."""
    for item in items:
        if getattr(item, attribute) == wanted:
            return item
    known = ", ".join(getattr(item, attribute) for item in items) or "none"
    raise KeyError(f"{owner} has no {attribute} {wanted!r} (known: {known})")


def object_types(library: str | Path | None = None) -> tuple[str, ...]:
    return names(library_folder(library), "objects")


def load_object(type_name: str, library: str | Path | None = None) -> ObjectModel:
    """The validated object type; raises :class:`ModelLibraryError` naming the file, field, reason."""
    return _load_object(library_folder(library), type_name)


@functools.cache
def _load_object(folder: Path, type_name: str) -> ObjectModel:
    fields = Fields.of(read_document(folder, "objects", type_name))
    links = _links(fields.records("links", default=[]))
    model = ObjectModel(
        type_name=type_name,
        description=fields.text("description"),
        geometry=_geometry(fields),
        mass_kg=fields.number("mass_kg", POSITIVE),
        center_of_mass_m=fields.vector("center_of_mass_m", 3),
        friction=_friction(fields.mapping("friction")),
        restitution=fields.number("restitution", FRACTION),
        rgba=fields.vector("rgba", 4, FRACTION),
        fixed=fields.flag("fixed"),
        symmetry=_symmetry(fields.mapping("symmetry")),
        grasps=_grasps(fields.records("grasps", default=[]), ["base", *(link.name for link in links)]),
        links=links,
        affordances=_affordances(fields.mapping("affordances", default={})),
        compliance=tuple(_profile(task, profile)
                         for task, profile in fields.entries("compliance", default={})),
    )
    fields.refuse_unknown()
    return model


def _geometry(fields: Fields) -> tuple[Shape, ...]:
    return tuple(copy for shape in fields.records("geometry", min_count=1)
                 for copy in _yaw_copies(shape, _shape(shape)))


def _shape(shape: Fields) -> Shape:
    kind = shape.choice("shape", ("box", "sphere", "cylinder"))
    pose = dict(position_m=shape.vector("position_m", 3, default=[0, 0, 0]),
                orientation=shape.quaternion("orientation", default=[0, 0, 0, 1]))
    if kind == "box":
        return Box(size_m=shape.vector("size_m", 3, POSITIVE), **pose)
    if kind == "sphere":
        return Sphere(radius_m=shape.number("radius_m", POSITIVE), **pose)
    return Cylinder(radius_m=shape.number("radius_m", POSITIVE), length_m=shape.number("length_m", POSITIVE),
                    **pose)


def _yaw_copies(fields: Fields, item):
    """``yaw_copies: n`` stands for n copies of a shape or grasp evenly turned about the object's
    z axis: a ring of walls, or grasps from every side of a symmetric object."""
    count = fields.integer("yaw_copies", Interval(1), default=1)
    for i in range(count):
        turn = Rotation.from_euler("z", 2 * math.pi * i / count)
        orientation = turn * Rotation.from_quat(item.orientation)
        changes = dict(position_m=_floats(turn.apply(item.position_m)),
                       orientation=_floats(orientation.as_quat(canonical=True)))
        if isinstance(item, Grasp):
            changes.update(approach=_floats(turn.apply(item.approach)),
                           name=item.name if count == 1 else f"{item.name}_{round(360 * i / count)}")
        yield replace(item, **changes)


def _grasps(records: list[Fields], links: list[str]) -> tuple[Grasp, ...]:
    grasps: list[Grasp] = []
    for record in records:
        for grasp in _yaw_copies(record, _grasp(record, links)):
            if any(grasp.name == other.name for other in grasps):
                raise record.error("name", f"grasp name {grasp.name!r} is used twice")
            grasps.append(grasp)
    return tuple(grasps)


def _grasp(grasp: Fields, links: list[str]) -> Grasp:
    orientation = grasp.quaternion("orientation")
    approach = grasp.unit_vector("approach")
    palm_normal = Rotation.from_quat(orientation).apply([0, 0, 1])
    if np.dot(approach, palm_normal) < 1 - UNIT_TOLERANCE:
        raise grasp.error("approach", "must be the grasp frame's z axis, which the orientation puts at "
                          f"{np.round(palm_normal, 3).tolist()}")
    return Grasp(
        name=grasp.text("name"),
        link=grasp.choice("link", links, default="base"),
        position_m=grasp.vector("position_m", 3),
        orientation=orientation,
        approach=approach,
        launch_distance_m=grasp.number("launch_distance_m", POSITIVE),
        cone=_cone(grasp.mapping("cone")),
        preshape=_preshape(grasp.mapping("preshape")),
        squeeze=grasp.number("squeeze", FRACTION),
        pinch=grasp.flag("pinch", default=False),
        tolerance_m=grasp.number("tolerance_m", POSITIVE) if "tolerance_m" in grasp else math.inf,
    )


def _cone(cone: Fields) -> CaptureCone:
    return CaptureCone(half_angle_rad=cone.number("half_angle_rad", _CONE_HALF_ANGLE),
                       radius_m=cone.number("radius_m", POSITIVE))


def _preshape(preshape: Fields) -> Preshape:
    return Preshape(*(preshape.number(key, _INNER_LINK) for key in ("f1_rad", "f2_rad", "f3_rad")),
                    spread_rad=preshape.number("spread_rad", _SPREAD))


def _friction(friction: Fields) -> Friction:
    return Friction(*(friction.number(key, NON_NEGATIVE) for key in ("lateral", "rolling", "spinning")))


def _symmetry(symmetry: Fields) -> Symmetry:
    period = symmetry.number("yaw_period_rad", NON_NEGATIVE)
    if period and abs(2 * math.pi / period - round(2 * math.pi / period)) > UNIT_TOLERANCE:
        raise symmetry.error("yaw_period_rad", f"must be 2 pi / n, n whole (or 0: any yaw), got {period:g}")
    return Symmetry(yaw_period_rad=period, any_face_up=symmetry.flag("any_face_up"))


def _links(records: list[Fields]) -> tuple[Link, ...]:
    links: list[Link] = []
    for link in records:
        taken = ["base", *(earlier.name for earlier in links)]
        name = link.text("name")
        if name in taken:
            raise link.error("name", f"{name!r} is taken: a link needs a name of its own, not 'base'")
        links.append(Link(name=name, parent=link.choice("parent", taken), hinge=_hinge(link.mapping("hinge")),
                          mass_kg=link.number("mass_kg", POSITIVE),
                          center_of_mass_m=link.vector("center_of_mass_m", 3), geometry=_geometry(link)))
    return tuple(links)


def _hinge(hinge: Fields) -> Hinge:
    lower = hinge.number("lower_rad")
    upper = hinge.number("upper_rad", Interval(lower))
    return Hinge(origin_m=hinge.vector("origin_m", 3), axis=hinge.unit_vector("axis"), lower_rad=lower,
                 upper_rad=upper, friction_n_m=hinge.number("friction_n_m", NON_NEGATIVE))


def _affordances(affordances: Fields) -> Affordances:
    return Affordances(pour=_pour(affordances.mapping("pour")) if "pour" in affordances else None,
                       fill=_fill(affordances.mapping("fill")) if "fill" in affordances else None)


def _pour(pour: Fields) -> Pour:
    return Pour(position_m=pour.vector("position_m", 3), orientation=pour.quaternion("orientation"),
                tilt_axis=pour.unit_vector("tilt_axis"),
                tilt_angle_rad=pour.number("tilt_angle_rad", _POUR_TILT))


def _fill(fill: Fields) -> Fill:
    return Fill(opening_m=fill.vector("opening_m", 3), radius_m=fill.number("radius_m", POSITIVE))


def _profile(task: str, profile: Fields) -> ComplianceProfile:
    return ComplianceProfile(task=task, reference_force_n=profile.vector("reference_force_n", 3),
                             deadband_n=profile.number("deadband_n", NON_NEGATIVE),
                             gain_scale=profile.number("gain_scale", NON_NEGATIVE))


def _floats(values) -> tuple[float, ...]:
    return tuple(float(x) for x in values)

