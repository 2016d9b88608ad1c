"""The robot description: the WAM, its wrist F/T sensor and the BarrettHand, read from YAML.

Conventions: SI units, angles in radians, joint order J1..J7, quaternions (x, y, z, w). World frame
= the WAM base frame: origin at the centre of the base mounting plate, x toward the table, z up.
The arm's link frames are standard (Spong) DH frames; DH frame 0, the J1/J2 frame, sits
``arm.j1_height_m`` (0.346 m) above the plate and frame 7 is the flange.

The file is validated on load and refused with :class:`RobotDescriptionError`, whose message names
the file, the field and the reason, so that a bad edit never reaches the emulator or the servo.
"""

from dataclasses import dataclass
from dataclasses import fields as dataclass_fields
from pathlib import Path
from typing import NoReturn

import numpy as np
import yaml

from ait.config_error import ConfigError

DEFAULT_DESCRIPTION_PATH = Path(__file__).resolve().parents[2] / "model_library" / "robot" / "wam7_bh8.yaml"
N_ARM_JOINTS = 7


class RobotDescriptionError(ConfigError):
    """A robot description that cannot be used; the message names the file, the field and why."""


@dataclass(frozen=True)
class Box:
    """A solid box with its edges along the axes of its link's frame."""

    size_m: tuple[float, float, float]
    center_m: tuple[float, float, float]


@dataclass(frozen=True)
class Cylinder:
    """A solid cylinder whose axis is the ``axis`` ("x", "y" or "z") of its link's frame."""

    radius_m: float
    length_m: float
    axis: str
    center_m: tuple[float, float, float]


Shape = Box | Cylinder


@dataclass(frozen=True)
class Body:
    """A rigid part whose mass is spread uniformly over its shapes: an approximate inertia."""

    mass_kg: float
    shapes: tuple[Shape, ...]


@dataclass(frozen=True)
class JointLimits:
    """One joint's range and the speed and effort its motor can give."""

    lower_rad: float
    upper_rad: float
    velocity_rad_s: float
    effort_n_m: float


@dataclass(frozen=True, eq=False)
class Arm:
    """The WAM: DH table, limits as arrays (the servo clips whole vectors) and links in DH frames."""

    j1_height_m: float
    dh: np.ndarray  # (7, 3): a_m, alpha_rad, d_m per joint
    position_limits_rad: np.ndarray  # (7, 2): lower, upper
    velocity_limits_rad_s: np.ndarray  # (7,)
    pid_torque_limits_n_m: np.ndarray  # (7,) the joint controller's share (gravity comes on top)
    motor_torque_limits_n_m: np.ndarray  # (7,) what the motors apply at most
    rotor_inertia_kg_m2: np.ndarray  # (7,) each drive's inertia reflected to its joint
    home_rad: np.ndarray  # (7,) Barrett's folded pose
    neutral_rad: np.ndarray  # (7,) the experiments' start: the hand over the table, palm down

    @property
    def poses_rad(self) -> dict[str, np.ndarray]:
        """The named poses (scenes name their start pose)."""
        return {"home": self.home_rad, "neutral": self.neutral_rad}
    links: tuple[Body, ...]  # link i in DH frame i


@dataclass(frozen=True)
class FtSensor:
    """The wrist F/T sensor on the flange; its frame is at its centre, axes as the flange's."""

    mass_kg: float
    radius_m: float
    thickness_m: float


@dataclass(frozen=True)
class Finger:
    """Where one finger sits on the palm; ``spread_sign`` 0 marks the thumb, which does not spread."""

    spread_axis_xy_m: tuple[float, float]
    knuckle_yaw_rad: float  # direction of the inner joint from the spread axis at zero spread
    spread_sign: int  # +1 or -1: spread direction about the palm z


@dataclass(frozen=True)
class FingerGeometry:
    """What the three fingers share (Barrett's Dw, A1, A2, A3), masses included."""

    knuckle_height_m: float
    knuckle_radius_m: float
    inner_length_m: float
    outer_length_m: float
    outer_prebend_rad: float
    width_m: float
    thickness_m: float
    knuckle_box_m: tuple[float, float, float]
    knuckle_mass_kg: float
    inner_mass_kg: float
    outer_mass_kg: float
    pad_stiffness_n_m: float  # the links' rubber skin: contacts are springs, not rigid
    pad_damping_n_s_m: float


@dataclass(frozen=True)
class Hand:
    """The BarrettHand, in the hand frame: on the sensor face, z out of the palm, y toward F3."""

    mount_yaw_rad: float
    grasp_height_m: float
    palm: Body
    fingers: tuple[Finger, Finger, Finger]
    finger: FingerGeometry
    spread: JointLimits
    inner: JointLimits
    outer: JointLimits
    outer_per_inner: float


@dataclass(frozen=True, eq=False)
class RobotDescription:
    """The whole robot; compared by identity, so that models derived from it can be cached."""

    base: Body
    arm: Arm
    ft_sensor: FtSensor
    hand: Hand


def load_description(path: str | Path = DEFAULT_DESCRIPTION_PATH) -> RobotDescription:
    """Reads and validates a robot description file."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise RobotDescriptionError(f"{path}: cannot read: {exc}") from None
    fields = _Field(data, "", path).mapping("base", "arm", "ft_sensor", "hand")
    return RobotDescription(
        base=_body(fields["base"]),
        arm=_arm(fields["arm"]),
        ft_sensor=_ft_sensor(fields["ft_sensor"]),
        hand=_hand(fields["hand"]),
    )


class _Field:
    """One value of the file with its dotted name, so that every error names the file and the field."""

    def __init__(self, value, name: str, path):
        self.value, self.name, self.path = value, name, path

    def fail(self, reason: str) -> NoReturn:
        raise RobotDescriptionError(f"{self.path}: {self.name or 'top level'}: {reason}")

    def sub(self, key: str | int, value=None) -> "_Field":
        """The field ``key`` inside this one (a list index or a mapping key)."""
        name = f"{self.name}[{key}]" if isinstance(key, int) else f"{self.name}.{key}".lstrip(".")
        return _Field(value, name, self.path)

    def mapping(self, *keys: str) -> dict[str, "_Field"]:
        """The fields of a mapping that must have exactly ``keys``."""
        if not isinstance(self.value, dict):
            self.fail("expected a mapping")
        for key in keys:
            if key not in self.value:
                self.sub(key).fail("missing")
        for key in self.value:
            if key not in keys:
                self.sub(str(key)).fail(f"unknown field (expected {', '.join(keys)})")
        return {key: self.sub(key, self.value[key]) for key in keys}

    def items(self, count: int | None = None) -> list["_Field"]:
        if not isinstance(self.value, list) or not self.value:
            self.fail("expected a non-empty list")
        if count is not None and len(self.value) != count:
            self.fail(f"expected {count} entries, got {len(self.value)}")
        return [self.sub(i, value) for i, value in enumerate(self.value)]

    def array(self, shape: tuple[int, ...], positive: bool = False) -> np.ndarray:
        """A read-only float array of exactly ``shape``, every entry a finite number."""
        try:
            entries = np.array(self.value, dtype=object)
        except ValueError:
            entries = np.empty(0, dtype=object)
        if entries.shape != shape:
            self.fail(f"expected numbers of shape {shape}")
        if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in entries.flat):
            self.fail("expected numbers")
        values = entries.astype(float)
        if not np.isfinite(values).all():
            self.fail("not finite")
        if positive and not (values > 0).all():
            self.fail("must be positive")
        values.setflags(write=False)
        return values

    def numbers(self, count: int, positive: bool = False) -> tuple[float, ...]:
        return tuple(self.array((count,), positive).tolist())

    def number(self, positive: bool = False) -> float:
        return float(self.array((), positive))


def _body(field: _Field) -> Body:
    fields = field.mapping("mass_kg", "shapes")
    return Body(fields["mass_kg"].number(positive=True), tuple(_shape(item) for item in fields["shapes"].items()))


def _shape(field: _Field) -> Shape:
    if isinstance(field.value, dict) and "box_m" in field.value:
        fields = field.mapping("box_m", "center_m")
        return Box(fields["box_m"].numbers(3, positive=True), fields["center_m"].numbers(3))
    if isinstance(field.value, dict) and "cylinder_m" in field.value:
        fields = field.mapping("cylinder_m", "axis", "center_m")
        radius, length = fields["cylinder_m"].numbers(2, positive=True)
        if fields["axis"].value not in ("x", "y", "z"):
            fields["axis"].fail("expected x, y or z")
        return Cylinder(radius, length, fields["axis"].value, fields["center_m"].numbers(3))
    field.fail("a shape has box_m: [x, y, z] or cylinder_m: [radius, length] with an axis")


def _arm(field: _Field) -> Arm:
    fields = field.mapping("j1_height_m", "dh", "position_limits_rad", "velocity_limits_rad_s",
                           "pid_torque_limits_n_m", "motor_torque_limits_n_m", "rotor_inertia_kg_m2", "home_rad",
                           "neutral_rad", "links")
    limits = fields["position_limits_rad"].array((N_ARM_JOINTS, 2))
    for i, (lower, upper) in enumerate(limits):
        if lower >= upper:
            fields["position_limits_rad"].sub(i).fail("lower limit not below upper")
    return Arm(
        j1_height_m=fields["j1_height_m"].number(positive=True),
        dh=fields["dh"].array((N_ARM_JOINTS, 3)),
        position_limits_rad=limits,
        velocity_limits_rad_s=fields["velocity_limits_rad_s"].array((N_ARM_JOINTS,), positive=True),
        pid_torque_limits_n_m=fields["pid_torque_limits_n_m"].array((N_ARM_JOINTS,), positive=True),
        motor_torque_limits_n_m=fields["motor_torque_limits_n_m"].array((N_ARM_JOINTS,), positive=True),
        rotor_inertia_kg_m2=fields["rotor_inertia_kg_m2"].array((N_ARM_JOINTS,), positive=True),
        home_rad=_pose(fields["home_rad"], limits),
        neutral_rad=_pose(fields["neutral_rad"], limits),
        links=tuple(_body(item) for item in fields["links"].items(N_ARM_JOINTS)),
    )


def _pose(field: _Field, limits: np.ndarray) -> np.ndarray:
    pose = field.array((N_ARM_JOINTS,))
    for i, (angle, (lower, upper)) in enumerate(zip(pose, limits)):
        if not lower <= angle <= upper:
            field.sub(i).fail("outside position_limits_rad")
    return pose


def _ft_sensor(field: _Field) -> FtSensor:
    fields = field.mapping("mass_kg", "radius_m", "thickness_m")
    return FtSensor(**{name: f.number(positive=True) for name, f in fields.items()})


def _hand(field: _Field) -> Hand:
    fields = field.mapping("mount_yaw_rad", "grasp_height_m", "palm", "fingers", "finger",
                           "spread", "inner", "outer", "outer_per_inner")
    fingers = tuple(_finger(item) for item in fields["fingers"].items(3))
    if [finger.spread_sign == 0 for finger in fingers] != [False, False, True]:
        fields["fingers"].fail("F1 and F2 spread (spread_sign +1 or -1), F3 does not (0)")
    return Hand(
        mount_yaw_rad=fields["mount_yaw_rad"].number(),
        grasp_height_m=fields["grasp_height_m"].number(positive=True),
        palm=_body(fields["palm"]),
        fingers=fingers,
        finger=_finger_geometry(fields["finger"]),
        spread=_joint_limits(fields["spread"]),
        inner=_joint_limits(fields["inner"]),
        outer=_joint_limits(fields["outer"]),
        outer_per_inner=fields["outer_per_inner"].number(positive=True),
    )


def _finger(field: _Field) -> Finger:
    fields = field.mapping("spread_axis_xy_m", "knuckle_yaw_rad", "spread_sign")
    sign = fields["spread_sign"].value
    if sign not in (-1, 0, 1) or isinstance(sign, bool):
        fields["spread_sign"].fail("expected -1, 0 or 1")
    return Finger(fields["spread_axis_xy_m"].numbers(2), fields["knuckle_yaw_rad"].number(), sign)


def _finger_geometry(field: _Field) -> FingerGeometry:
    fields = field.mapping(*(f.name for f in dataclass_fields(FingerGeometry)))
    values = {name: f.number(positive=True) for name, f in fields.items() if name != "knuckle_box_m"}
    return FingerGeometry(**values, knuckle_box_m=fields["knuckle_box_m"].numbers(3, positive=True))


def _joint_limits(field: _Field) -> JointLimits:
    fields = field.mapping(*(f.name for f in dataclass_fields(JointLimits)))
    limits = JointLimits(
        lower_rad=fields["lower_rad"].number(),
        upper_rad=fields["upper_rad"].number(),
        velocity_rad_s=fields["velocity_rad_s"].number(positive=True),
        effort_n_m=fields["effort_n_m"].number(positive=True),
    )
    if limits.lower_rad >= limits.upper_rad:
        field.fail("lower_rad not below upper_rad")
    return limits
