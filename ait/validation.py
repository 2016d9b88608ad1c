"""Validation of every message type: what a decoded message must satisfy to be acted on.

The runtime calls :func:`validate` on every message it receives and publishes. A structural check
is derived from the generated type itself (floating-point fields finite, variable-length arrays as
long as their size field, nested types recursively); the rules below add what the types cannot say:
enum ranges, unit quaternions, value ranges and byte-array sizes. Reasons are short and free of
values, so that they can be counted per reason.

It runs for every message at 500 Hz, so each type's check is compiled once, as codecs.py does, into
straight-line code from the generated metadata (``__slots__``, ``__typenames__``,
``__dimensions__``) followed by the type's rule. The floating-point fields are summed with
``math.fsum`` in one expression, which is finite only if every field is (a nan or an infinity
makes it nan or infinite, or raises, as does an intermediate overflow); only when it is not are the
fields looked at one by one, in order, for the reason. The hot rules test their conditions inline
rather than through the helpers, a call each.
"""

import functools
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ait import msgs

# Contract-level bounds: beyond these a value is absurd whatever the service's own limits.
MAX_USER_SPEED_M_S = 2.0
MAX_ANGULAR_SPEED_RAD_S = 2 * math.pi
MAX_FINGER_SPEED_RAD_S = 10.0
INNER_LINK_MAX_RAD = 2.443
SPREAD_MAX_RAD = math.pi
ANGLE_TOLERANCE_RAD = 0.1  # measured angles may overshoot their range slightly
QUATERNION_NORM_TOLERANCE = 1e-3
# The arm's 500 Hz types: ten times the hardware's figures (the robot description), or past any
# joint's range. Beyond them a reading or a command is absurd (1e308 rad, 1e12 N m), not something to
# compute with: the servo's torques from such a state were not finite.
MAX_JOINT_ANGLE_RAD = 2 * math.pi  # every WAM joint's range (J5: -4.76..1.24 rad) lies within
MAX_JOINT_SPEED_RAD_S = 25.0  # the fastest joints' limit, 2.5 rad/s
MAX_JOINT_TORQUE_N_M = 600.0  # the strongest motor's, J2's 60 N m
MAX_WRIST_FORCE_N = 2000.0  # per axis
MAX_WRIST_TORQUE_N_M = 200.0  # per axis
# Positions, world frame (the WAM's base): a pose the arm is sent to lies within its reach (the grasp
# point is at most 1.4 m from the base), and what is seen or placed lies within the lab (the camera's
# depth ends at 4 m). The simulator's truth has no bound: an object that falls off the table falls on.
MAX_REACH_M = 1.5
MAX_SCENE_M = 10.0
MAX_STRING_CHARS = 4096  # any string field (a heartbeat's detail lists every service's problem)
MAX_OPERATOR_NAME_CHARS = 64
SERVICE_NAME = re.compile(r"[a-z][a-z0-9_]{0,39}")  # what a service's name looks like (services.NAMES)


class InvalidMessage(ValueError):
    """A message that decoded but must not be acted on; ``reason`` is stable and countable."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def validate(msg) -> None:
    """Raises :class:`InvalidMessage` if ``msg`` breaks the contract of its type."""
    validator(type(msg))(msg)


@functools.cache
def validator(msg_type: type) -> Callable[[object], None]:
    """What :func:`validate` does for messages of ``msg_type`` (structure and rule, compiled on first
    use), for a caller that knows the type ahead (the runtime, once per channel)."""
    return _compiled(msg_type, _RULES.get(msg_type))


def check(condition: bool, reason: str) -> None:
    if not condition:
        raise InvalidMessage(reason)


# --- structure, derived from the generated type ------------------------------------------------

_FLOATS = frozenset({"double", "float"})
_PRIMITIVES = frozenset({"int8_t", "int16_t", "int32_t", "int64_t", "boolean", "byte", "string"}) | _FLOATS


@dataclass(frozen=True)
class _Structure:
    """What the structural check looks at in one type, worked out once per type."""

    sized: tuple[tuple[str, str], ...]  # (array, its size field)
    strings: tuple[str, ...]
    string_arrays: tuple[str, ...]
    floats: tuple[str, ...]
    float_arrays: tuple[str, ...]
    nested: tuple[str, ...]
    nested_arrays: tuple[str, ...]


def _structure(msg_type: type) -> _Structure:
    sized, strings, string_arrays, floats, float_arrays, nested, nested_arrays = [], [], [], [], [], [], []
    for name, typename, dims in zip(msg_type.__slots__, msg_type.__typenames__, msg_type.__dimensions__):
        is_float, is_string, is_struct = typename in _FLOATS, typename == "string", typename not in _PRIMITIVES
        if dims is None:
            (floats if is_float else strings if is_string else nested if is_struct else []).append(name)
            continue
        if isinstance(dims[0], str):
            sized.append((name, dims[0]))
        (float_arrays if is_float else string_arrays if is_string else nested_arrays if is_struct else []).append(name)
    return _Structure(tuple(sized), tuple(strings), tuple(string_arrays), tuple(floats), tuple(float_arrays),
                      tuple(nested), tuple(nested_arrays))


@functools.cache
def _structure_check(msg_type: type) -> Callable[[object], None]:
    """The structural check alone: what a nested message gets (its rule, if any, is its parent's)."""
    return _compiled(msg_type, None)


def _compiled(msg_type: type, rule: Callable | None) -> Callable[[object], None]:
    """Writes the type's structural check, then a call of its rule, and compiles them. In order: array
    lengths, string lengths, floats, float arrays, nested messages, arrays of them (the first
    failure's reason)."""
    plan = _structure(msg_type)
    env = {"InvalidMessage": InvalidMessage, "isfinite": math.isfinite, "fsum": math.fsum,
           "structure": _structure_check, "rule": rule}
    body = []
    for name, size in plan.sized:
        body += [f"if len(msg.{name}) != msg.{size}:", f"    raise InvalidMessage({f'length of {name}'!r})"]
    for name in plan.strings:
        body += [f"if len(msg.{name}) > {MAX_STRING_CHARS}:", f"    raise InvalidMessage({f'{name} too long'!r})"]
    for name in plan.string_arrays:
        body += [f"if msg.{name} and max(map(len, msg.{name})) > {MAX_STRING_CHARS}:",
                 f"    raise InvalidMessage({f'{name} too long'!r})"]
    # plain floats added (fsum gives them): no numpy arithmetic on a service's numpy scalars
    terms = [f"fsum(msg.{name})" for name in plan.float_arrays]
    if plan.floats:
        terms.insert(0, f"fsum(({''.join(f'msg.{name}, ' for name in plan.floats)}))")
    if terms:
        body += ["try:", f"    finite = isfinite({' + '.join(terms)})",
                 "except (TypeError, ValueError, OverflowError):", "    finite = False",
                 "if not finite:  # which field, or only an overflow of the sum"]
        for name in plan.floats:
            body += [f"    if not isfinite(msg.{name}):", f"        raise InvalidMessage({f'non-finite {name}'!r})"]
        for name in plan.float_arrays:
            body += [f"    if not all(map(isfinite, msg.{name})):",
                     f"        raise InvalidMessage({f'non-finite {name}'!r})"]
    for name in plan.nested:
        body.append(f"structure(type(msg.{name}))(msg.{name})")
    for name in plan.nested_arrays:
        body += [f"for item in msg.{name}:", "    structure(type(item))(item)"]
    if rule is not None:
        body.append("rule(msg)")
    source = "\n".join(["def validate(msg):", *(f"    {line}" for line in body or ["pass"]), ""])
    exec(compile(source, f"<validation of {msg_type.__name__}>", "exec"), env)
    return env["validate"]


# --- helpers for the rules ---------------------------------------------------------------------

def _enum_values(msg_type: type, prefix: str) -> frozenset[int]:
    values = frozenset(v for k, v in vars(msg_type).items() if k.startswith(prefix) and isinstance(v, int))
    assert values, f"{msg_type.__name__} has no constants {prefix}*"
    return values


def _enum(value: int, allowed: frozenset[int], field: str) -> None:
    if value not in allowed:
        raise InvalidMessage(f"unknown {field}")


def _unit_quaternion(q: Sequence[float], field: str) -> None:
    if not abs(math.hypot(*q) - 1.0) <= QUATERNION_NORM_TOLERANCE:
        raise InvalidMessage(f"{field} not a unit quaternion")


def _within(value: float, low: float, high: float, field: str) -> None:
    if not low <= value <= high:
        raise InvalidMessage(f"{field} out of range")


def _norm_at_most(vector: Sequence[float], limit: float, field: str) -> None:
    if not math.hypot(*vector) <= limit:
        raise InvalidMessage(f"{field} too large")


def _within_reach(position: Sequence[float], field: str) -> None:
    if not math.hypot(*position) <= MAX_REACH_M:
        raise InvalidMessage(f"{field} out of reach")


def in_scene(position: Sequence[float]) -> bool:
    """Whether a position (world frame) lies within the lab, where what is seen or placed lies."""
    return math.hypot(*position) <= MAX_SCENE_M


def _within_scene(position: Sequence[float], field: str) -> None:
    if not in_scene(position):
        raise InvalidMessage(f"{field} outside the scene")


# --- rules per type ----------------------------------------------------------------------------

_SAFETY = _enum_values(msgs.wam_state_t, "SAFETY_")
_DEPTH_ENCODINGS = _enum_values(msgs.camera_rgbd_t, "DEPTH_")
_COLOR_ENCODINGS = _enum_values(msgs.camera_rgbd_t, "COLOR_")
_HAND_MOTOR_MODES = _enum_values(msgs.hand_command_t, "MODE_")
_SIM_OPS = _enum_values(msgs.sim_control_t, "OP_")
_TARGET_MODES = _enum_values(msgs.servo_target_t, "TARGET_")
_TARGET_HAND_MODES = _enum_values(msgs.servo_target_t, "HAND_")
_ASSIST_MODES = _enum_values(msgs.assist_status_t, "MODE_")
_ASSIST_HAND = _enum_values(msgs.assist_status_t, "HAND_")
_ACTIONS = _enum_values(msgs.task_t, "ACTION_")
_EVENTS = _enum_values(msgs.trial_event_t, "EVENT_")
_HEARTBEAT_STATES = _enum_values(msgs.heartbeat_t, "STATE_")
_OPERATOR_OPS = _enum_values(msgs.operator_command_t, "OP_")
_DESTINED_ACTIONS = frozenset({msgs.task_t.ACTION_REACH, msgs.task_t.ACTION_TRANSPORT})
_MOTOR_MAX_RAD = (INNER_LINK_MAX_RAD, INNER_LINK_MAX_RAD, INNER_LINK_MAX_RAD, SPREAD_MAX_RAD)
_MODE_POSITION, _MODE_VELOCITY = msgs.hand_command_t.MODE_POSITION, msgs.hand_command_t.MODE_VELOCITY
_TARGET_POSE, _HAND_PRESET = msgs.servo_target_t.TARGET_POSE, msgs.servo_target_t.HAND_PRESET
_INNER_LOW, _INNER_HIGH = -ANGLE_TOLERANCE_RAD, INNER_LINK_MAX_RAD + ANGLE_TOLERANCE_RAD
_SPREAD_LOW, _SPREAD_HIGH = -ANGLE_TOLERANCE_RAD, SPREAD_MAX_RAD + ANGLE_TOLERANCE_RAD

# The rules of the types sent at 500 Hz or with every user command test their conditions inline (a
# helper is a call each). Their floats are finite by then, so a range over an array is its min and
# max (an empty array passes, as all() of nothing does).


def _wam_state(m: msgs.wam_state_t) -> None:
    if m.safety not in _SAFETY:
        raise InvalidMessage("unknown safety")
    q, qd, tau = m.position, m.velocity, m.torque
    if len(q) and not (-MAX_JOINT_ANGLE_RAD <= min(q) and max(q) <= MAX_JOINT_ANGLE_RAD):
        raise InvalidMessage("position out of range")
    if len(qd) and not (-MAX_JOINT_SPEED_RAD_S <= min(qd) and max(qd) <= MAX_JOINT_SPEED_RAD_S):
        raise InvalidMessage("velocity out of range")
    if len(tau) and not (-MAX_JOINT_TORQUE_N_M <= min(tau) and max(tau) <= MAX_JOINT_TORQUE_N_M):
        raise InvalidMessage("torque out of range")


def _wam_command(m: msgs.wam_command_t) -> None:
    tau = m.torque
    if len(tau) and not (-MAX_JOINT_TORQUE_N_M <= min(tau) and max(tau) <= MAX_JOINT_TORQUE_N_M):
        raise InvalidMessage("torque out of range")


def _wam_ft(m: msgs.wam_ft_t) -> None:
    force, torque = m.force, m.torque
    if len(force) and not (-MAX_WRIST_FORCE_N <= min(force) and max(force) <= MAX_WRIST_FORCE_N):
        raise InvalidMessage("force out of range")
    if len(torque) and not (-MAX_WRIST_TORQUE_N_M <= min(torque) and max(torque) <= MAX_WRIST_TORQUE_N_M):
        raise InvalidMessage("torque out of range")


def _hand_state(m: msgs.hand_state_t) -> None:
    if not _SPREAD_LOW <= m.spread <= _SPREAD_HIGH:
        raise InvalidMessage("spread out of range")
    if len(m.inner) and not (_INNER_LOW <= min(m.inner) and max(m.inner) <= _INNER_HIGH):
        raise InvalidMessage("inner out of range")
    if len(m.pad_force) and not min(m.pad_force) >= 0.0:
        raise InvalidMessage("negative pad_force")


def _hand_command(m: msgs.hand_command_t) -> None:
    for mode, value, high in zip(m.mode, m.value, _MOTOR_MAX_RAD):
        if mode not in _HAND_MOTOR_MODES:
            raise InvalidMessage("unknown mode")
        if mode == _MODE_POSITION:
            if not 0.0 <= value <= high:
                raise InvalidMessage("position value out of range")
        elif mode == _MODE_VELOCITY and not -MAX_FINGER_SPEED_RAD_S <= value <= MAX_FINGER_SPEED_RAD_S:
            raise InvalidMessage("velocity value out of range")
    if len(m.max_effort) and not (0.0 <= min(m.max_effort) and max(m.max_effort) <= 1.0):
        raise InvalidMessage("max_effort out of range")


def _sim_object(m: msgs.sim_object_t) -> None:
    check(bool(m.name), "empty name")
    _unit_quaternion(m.orientation, "orientation")


def _sim_truth(m: msgs.sim_truth_t) -> None:
    for obj in m.objects:
        _sim_object(obj)


def _sim_control(m: msgs.sim_control_t) -> None:
    _enum(m.op, _SIM_OPS, "op")
    if m.op != msgs.sim_control_t.OP_RESET:
        check(bool(m.name), "empty name")
    if m.op == msgs.sim_control_t.OP_SPAWN:
        check(bool(m.type), "empty type")
    if m.op in (msgs.sim_control_t.OP_SPAWN, msgs.sim_control_t.OP_PLACE):
        _unit_quaternion(m.orientation, "orientation")
        _within_scene(m.position, "position")


def _camera_rgbd(m: msgs.camera_rgbd_t) -> None:
    check(m.width > 0 and m.height > 0, "empty image")
    check(m.fx > 0 and m.fy > 0, "focal length not positive")
    check(m.depth_scale > 0, "depth_scale not positive")
    _enum(m.depth_encoding, _DEPTH_ENCODINGS, "depth_encoding")
    _enum(m.color_encoding, _COLOR_ENCODINGS, "color_encoding")
    check(m.depth_encoding != msgs.camera_rgbd_t.DEPTH_RAW or m.depth_size == 2 * m.width * m.height,
          "depth_size does not match width x height")
    check(m.color_encoding != msgs.camera_rgbd_t.COLOR_RAW or m.color_size == 3 * m.width * m.height,
          "color_size does not match width x height")
    _unit_quaternion(m.orientation, "orientation")
    _within_scene(m.position, "position")


def _neural_bins(m: msgs.neural_bins_t) -> None:
    check(m.num_channels > 0, "no channels")
    check(m.bin_width_us > 0, "bin_width_us not positive")
    check(m.counts_size == 2 * m.num_channels, "counts_size does not match num_channels")
    # a little-endian int16 is negative when its high byte (the odd ones) is 0x80 or more
    check(bytes(m.counts)[1::2].isascii(), "negative counts")


def _user_command(m: msgs.user_command_t) -> None:
    if not math.hypot(*m.velocity) <= MAX_USER_SPEED_M_S:
        raise InvalidMessage("velocity too large")
    if not -1.0 <= m.grasp_velocity <= 1.0:
        raise InvalidMessage("grasp_velocity out of range")


def _detected_object(m: msgs.detected_object_t) -> None:
    check(m.track_id >= 0, "negative track_id")
    check(bool(m.type), "empty type")
    _unit_quaternion(m.orientation, "orientation")
    _within_scene(m.position, "position")
    _within(m.score, 0.0, 1.0, "score")


def _objects(m: msgs.objects_t) -> None:
    for obj in m.objects:
        _detected_object(obj)
    check(len({o.track_id for o in m.objects}) == len(m.objects), "duplicate track_id")


def _servo_target(m: msgs.servo_target_t) -> None:
    if m.translation_mode not in _TARGET_MODES:
        raise InvalidMessage("unknown translation_mode")
    if m.rotation_mode not in _TARGET_MODES:
        raise InvalidMessage("unknown rotation_mode")
    if m.hand_mode not in _TARGET_HAND_MODES:
        raise InvalidMessage("unknown hand_mode")
    if m.rotation_mode == _TARGET_POSE:
        if not abs(math.hypot(*m.orientation) - 1.0) <= QUATERNION_NORM_TOLERANCE:
            raise InvalidMessage("orientation not a unit quaternion")
        if not m.max_angular_speed > 0:
            raise InvalidMessage("max_angular_speed not positive")
    if m.translation_mode == _TARGET_POSE:
        if not m.max_linear_speed > 0:
            raise InvalidMessage("max_linear_speed not positive")
        if not math.hypot(*m.position) <= MAX_REACH_M:
            raise InvalidMessage("position out of reach")
    if not math.hypot(*m.linear_velocity) <= MAX_USER_SPEED_M_S:
        raise InvalidMessage("linear_velocity too large")
    if not math.hypot(*m.angular_velocity) <= MAX_ANGULAR_SPEED_RAD_S:
        raise InvalidMessage("angular_velocity too large")
    if not -1.0 <= m.hand_velocity <= 1.0:
        raise InvalidMessage("hand_velocity out of range")
    if not 0.0 <= m.squeeze <= 1.0:
        raise InvalidMessage("squeeze out of range")
    if m.hand_mode == _HAND_PRESET:
        check(all(0.0 <= a <= high for a, high in zip(m.hand_preset, _MOTOR_MAX_RAD)),
              "hand_preset out of range")


def _assist_status(m: msgs.assist_status_t) -> None:
    _enum(m.mode, _ASSIST_MODES, "mode")
    _enum(m.hand_assist, _ASSIST_HAND, "hand_assist")
    check(all(0.0 <= p <= 1.0 for p in m.goal_probability), "goal_probability out of range")
    if m.num_goals:
        check(abs(sum(m.goal_probability) - 1.0) <= 1e-6, "goal_probability does not sum to 1")
    _within(m.alpha, 0.0, 1.0, "alpha")


def _task(m: msgs.task_t) -> None:
    _enum(m.action, _ACTIONS, "action")
    check(m.lift_height >= 0, "negative lift_height")
    if m.action in _DESTINED_ACTIONS:
        _within_reach(m.destination, "destination")


def _trial_event(m: msgs.trial_event_t) -> None:
    _enum(m.event, _EVENTS, "event")
    check(m.elapsed_s >= 0, "negative elapsed_s")


def _heartbeat(m: msgs.heartbeat_t) -> None:
    _enum(m.state, _HEARTBEAT_STATES, "state")
    check(SERVICE_NAME.fullmatch(m.name) is not None, "name not a service name")


def _operator_command(m: msgs.operator_command_t) -> None:
    _enum(m.op, _OPERATOR_OPS, "op")
    check(len(m.operator_name) <= MAX_OPERATOR_NAME_CHARS, "operator_name too long")


_RULES: dict[type, Callable] = {
    msgs.wam_state_t: _wam_state,
    msgs.wam_command_t: _wam_command,
    msgs.wam_ft_t: _wam_ft,
    msgs.hand_state_t: _hand_state,
    msgs.hand_command_t: _hand_command,
    msgs.sim_object_t: _sim_object,
    msgs.sim_truth_t: _sim_truth,
    msgs.sim_control_t: _sim_control,
    msgs.camera_rgbd_t: _camera_rgbd,
    msgs.neural_bins_t: _neural_bins,
    msgs.user_command_t: _user_command,
    msgs.detected_object_t: _detected_object,
    msgs.objects_t: _objects,
    msgs.servo_target_t: _servo_target,
    msgs.assist_status_t: _assist_status,
    msgs.task_t: _task,
    msgs.trial_event_t: _trial_event,
    msgs.heartbeat_t: _heartbeat,
    msgs.operator_command_t: _operator_command,
}
