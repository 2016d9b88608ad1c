"""The compiled validation gives the verdicts and reasons of a straightforward one, on many random
and edge-case messages of every type.

The reference below is what the compiled one replaced: a structural check that walks the generated
metadata field by field with ``math.isfinite``, and the hot rules through their helpers, with numpy
for the neural counts; the rules left as they were, and the helpers, are the package's own. Both
must accept the same messages, refuse the same ones for the same reason, and fail alike (the same
exception type) on values that are not numbers.
"""

import functools
import math
from collections.abc import Callable

import numpy as np
import pytest

from ait import msgs, validation
from ait.runtime.codecs import codec
from ait.validation import (  # the package's helpers, whose code the compiled validation did not change
    _HAND_MOTOR_MODES,
    _MOTOR_MAX_RAD,
    _SAFETY,
    _TARGET_HAND_MODES,
    _TARGET_MODES,
    ANGLE_TOLERANCE_RAD,
    INNER_LINK_MAX_RAD,
    MAX_ANGULAR_SPEED_RAD_S,
    MAX_FINGER_SPEED_RAD_S,
    MAX_JOINT_ANGLE_RAD,
    MAX_JOINT_SPEED_RAD_S,
    MAX_JOINT_TORQUE_N_M,
    MAX_STRING_CHARS,
    MAX_USER_SPEED_M_S,
    MAX_WRIST_FORCE_N,
    MAX_WRIST_TORQUE_N_M,
    QUATERNION_NORM_TOLERANCE,
    SPREAD_MAX_RAD,
    InvalidMessage,
    _enum,
    _norm_at_most,
    _Structure,
    _unit_quaternion,
    _within,
    _within_reach,
    check,
    validate,
)
from tests.messages.test_bindings import TYPES

# --- the reference ---------------------------------------------------------------------------


def reference(msg) -> None:
    _check_structure(msg)
    rule = _RULES.get(type(msg))
    if rule is not None:
        rule(msg)


# --- structure, derived from the generated type ------------------------------------------------

_FLOATS = frozenset({"double", "float"})
_PRIMITIVES = frozenset({"int8_t", "int16_t", "int32_t", "int64_t", "boolean", "byte", "string"}) | _FLOATS


@functools.cache
def _structure(msg_type: type) -> _Structure:
    sized, strings, string_arrays, floats, float_arrays, nested, nested_arrays = [], [], [], [], [], [], []
    for name, typename, dims in zip(msg_type.__slots__, msg_type.__typenames__, msg_type.__dimensions__):
        if dims is None:
            {"double": floats, "float": floats, "string": strings}.get(
                typename, nested if typename not in _PRIMITIVES else []).append(name)
            continue
        if isinstance(dims[0], str):
            sized.append((name, dims[0]))
        {"double": float_arrays, "float": float_arrays, "string": string_arrays}.get(
            typename, nested_arrays if typename not in _PRIMITIVES else []).append(name)
    return _Structure(tuple(sized), tuple(strings), tuple(string_arrays), tuple(floats), tuple(float_arrays),
                      tuple(nested), tuple(nested_arrays))


def _check_structure(msg) -> None:
    plan = _structure(type(msg))
    # reasons are formatted only on failure: this runs for every message at 500 Hz
    for name, size in plan.sized:
        if len(getattr(msg, name)) != getattr(msg, size):
            raise InvalidMessage(f"length of {name}")
    for name in plan.strings:
        check(len(getattr(msg, name)) <= MAX_STRING_CHARS, f"{name} too long")
    for name in plan.string_arrays:
        check(all(len(text) <= MAX_STRING_CHARS for text in getattr(msg, name)), f"{name} too long")
    for name in plan.floats:
        if not math.isfinite(getattr(msg, name)):
            raise InvalidMessage(f"non-finite {name}")
    for name in plan.float_arrays:
        if not all(map(math.isfinite, getattr(msg, name))):
            raise InvalidMessage(f"non-finite {name}")
    for name in plan.nested:
        _check_structure(getattr(msg, name))
    for name in plan.nested_arrays:
        for item in getattr(msg, name):
            _check_structure(item)


# --- rules per type ----------------------------------------------------------------------------

def _all_within(values, bound: float, reason: str) -> None:
    check(all(-bound <= value <= bound for value in values), reason)


def _wam_state(m: msgs.wam_state_t) -> None:
    _enum(m.safety, _SAFETY, "safety")
    _all_within(m.position, MAX_JOINT_ANGLE_RAD, "position out of range")
    _all_within(m.velocity, MAX_JOINT_SPEED_RAD_S, "velocity out of range")
    _all_within(m.torque, MAX_JOINT_TORQUE_N_M, "torque out of range")


def _wam_command(m: msgs.wam_command_t) -> None:
    _all_within(m.torque, MAX_JOINT_TORQUE_N_M, "torque out of range")


def _wam_ft(m: msgs.wam_ft_t) -> None:
    _all_within(m.force, MAX_WRIST_FORCE_N, "force out of range")
    _all_within(m.torque, MAX_WRIST_TORQUE_N_M, "torque out of range")


def _hand_state(m: msgs.hand_state_t) -> None:
    tol = ANGLE_TOLERANCE_RAD
    _within(m.spread, -tol, SPREAD_MAX_RAD + tol, "spread")
    check(all(-tol <= a <= INNER_LINK_MAX_RAD + tol for a in m.inner), "inner out of range")
    check(all(f >= 0.0 for f in m.pad_force), "negative pad_force")


def _hand_command(m: msgs.hand_command_t) -> None:
    for mode, value, high in zip(m.mode, m.value, _MOTOR_MAX_RAD):
        _enum(mode, _HAND_MOTOR_MODES, "mode")
        if mode == msgs.hand_command_t.MODE_POSITION:
            _within(value, 0.0, high, "position value")
        elif mode == msgs.hand_command_t.MODE_VELOCITY:
            _within(value, -MAX_FINGER_SPEED_RAD_S, MAX_FINGER_SPEED_RAD_S, "velocity value")
    check(all(0.0 <= e <= 1.0 for e in m.max_effort), "max_effort out of range")


def _neural_bins(m: msgs.neural_bins_t) -> None:
    check(m.num_channels > 0, "no channels")
    check(m.bin_width_us > 0, "bin_width_us not positive")
    check(m.counts_size == 2 * m.num_channels, "counts_size does not match num_channels")
    check(int(np.frombuffer(m.counts, dtype="<i2").min()) >= 0, "negative counts")


def _user_command(m: msgs.user_command_t) -> None:
    _norm_at_most(m.velocity, MAX_USER_SPEED_M_S, "velocity")
    _within(m.grasp_velocity, -1.0, 1.0, "grasp_velocity")


def _servo_target(m: msgs.servo_target_t) -> None:
    _enum(m.translation_mode, _TARGET_MODES, "translation_mode")
    _enum(m.rotation_mode, _TARGET_MODES, "rotation_mode")
    _enum(m.hand_mode, _TARGET_HAND_MODES, "hand_mode")
    pose = msgs.servo_target_t.TARGET_POSE
    if m.rotation_mode == pose:
        _unit_quaternion(m.orientation, "orientation")
        check(m.max_angular_speed > 0, "max_angular_speed not positive")
    if m.translation_mode == pose:
        check(m.max_linear_speed > 0, "max_linear_speed not positive")
        _within_reach(m.position, "position")
    _norm_at_most(m.linear_velocity, MAX_USER_SPEED_M_S, "linear_velocity")
    _norm_at_most(m.angular_velocity, MAX_ANGULAR_SPEED_RAD_S, "angular_velocity")
    _within(m.hand_velocity, -1.0, 1.0, "hand_velocity")
    _within(m.squeeze, 0.0, 1.0, "squeeze")
    if m.hand_mode == msgs.servo_target_t.HAND_PRESET:
        check(all(0.0 <= a <= high for a, high in zip(m.hand_preset, _MOTOR_MAX_RAD)),
              "hand_preset out of range")


# the rules the compiled validation rewrote, as they were; the others are the package's
_RULES: dict[type, Callable] = {
    **validation._RULES,
    msgs.wam_state_t: _wam_state,
    msgs.wam_command_t: _wam_command,
    msgs.wam_ft_t: _wam_ft,
    msgs.hand_state_t: _hand_state,
    msgs.hand_command_t: _hand_command,
    msgs.neural_bins_t: _neural_bins,
    msgs.user_command_t: _user_command,
    msgs.servo_target_t: _servo_target,
}


# --- random and edge-case messages ---------------------------------------------------------------

NON_FINITE = (math.nan, -math.nan, math.inf, -math.inf)
HUGE = (1e308, -1e308, 1.7976931348623157e308, 1e300)  # finite, but a sum of two may overflow
# in and around the rules' bounds, signed zeros, the smallest subnormal
BOUNDS = (0.0, -0.0, 5e-324, -5e-324, 1.0, -1.0, 1.0 + 1e-16, 0.1, -0.1, -0.1 - 1e-9, 2.0, 2.0 + 1e-12,
          10.0, -10.0, 10.5, math.pi, math.pi + 0.1, 2 * math.pi, INNER_LINK_MAX_RAD,
          INNER_LINK_MAX_RAD + ANGLE_TOLERANCE_RAD, INNER_LINK_MAX_RAD + 0.2, 1.5, 3.0)
ENUMS = {"safety", "mode", "op", "translation_mode", "rotation_mode", "hand_mode", "hand_assist", "action",
         "event", "state", "depth_encoding", "color_encoding"}


def a_float(rng: np.random.Generator, bad: float):
    if not bad:  # a message likely to pass: every rule's range holds (0, 0.3]
        return float(rng.uniform(0.01, 0.3))
    r = rng.random()
    if r < bad:
        return NON_FINITE[rng.integers(len(NON_FINITE))]
    if r < 2 * bad:
        return HUGE[rng.integers(len(HUGE))]
    if r < 0.3:
        return BOUNDS[rng.integers(len(BOUNDS))]
    if r < 0.35:
        return int(rng.integers(-2, 3))  # an int where a float goes, as a service may publish
    return float(rng.uniform(-1.0, 1.0) * (0.3, 1.0, 3.0)[rng.integers(3)])


def a_quaternion(rng: np.random.Generator, bad: float) -> list:
    r = rng.random()
    q = rng.normal(size=4)
    if r < 0.5:
        return list(q / np.linalg.norm(q))  # unit: numpy scalars, as a service may publish
    if r < 0.7:  # at the tolerance, either side
        return [float(x) for x in q / np.linalg.norm(q) * (1 + QUATERNION_NORM_TOLERANCE * rng.uniform(0.9, 1.1))]
    if r < 0.8:
        return [0.0, 0.0, 0.0, 0.0]
    return [a_float(rng, bad) for _ in range(4)]


def a_sequence(values: list, rng: np.random.Generator, floats: bool):
    kind = rng.integers(4 if floats else 2)
    if kind == 0:
        return values
    if kind == 1:
        return tuple(values)
    if kind == 2:
        try:
            return np.array(values, dtype=float)
        except OverflowError:
            return values
    return [np.float64(v) if isinstance(v, float) else v for v in values]


def random_message(msg_type: type, rng: np.random.Generator, bad: float, depth: int = 0):
    msg = msg_type()
    sizes = {dims[0] for dims in msg_type.__dimensions__ if dims and isinstance(dims[0], str)}
    counts = {size: int(rng.integers(0, 4)) for size in sizes}
    if "counts_size" in sizes or "depth_size" in sizes:  # the byte arrays, below
        counts = {}
    for name, typename, dims in zip(msg_type.__slots__, msg_type.__typenames__, msg_type.__dimensions__):
        if name in counts:
            value = counts[name] + (int(rng.choice([-1, 1])) if rng.random() < 0.05 else 0)
            setattr(msg, name, value)
            continue
        if typename == "byte" or name in sizes:
            continue
        if dims is None:
            setattr(msg, name, _scalar(name, typename, rng, bad, depth))
            continue
        length = counts[dims[0]] if isinstance(dims[0], str) else dims[0]
        if isinstance(dims[0], int) and rng.random() < 0.03:
            length = int(rng.choice([0, length - 1, length + 1]))
        if name == "orientation" and length == 4:
            values = a_quaternion(rng, bad)
        elif name == "goal_probability" and rng.random() < 0.5 and length:
            values = [float(p) for p in rng.dirichlet(np.ones(length))]
        else:
            values = [_scalar(name, typename, rng, bad, depth) for _ in range(length)]
        setattr(msg, name, a_sequence(values, rng, typename == "double" and name != "goal_probability"))
    if msg_type is msgs.camera_rgbd_t:
        _frame(msg, rng, bad)
    if msg_type is msgs.neural_bins_t:
        _bins(msg, rng)
    return msg


def _scalar(name: str, typename: str, rng: np.random.Generator, bad: float, depth: int):
    if typename == "double":
        return a_float(rng, bad)
    if typename == "boolean":
        return bool(rng.integers(2))
    if typename == "string":
        return ("", "x", "arat_cube_5cm")[rng.integers(3)]
    if typename.startswith("int"):
        if name in ENUMS:
            return int(rng.integers(0, 2) if not bad else rng.integers(-1, 11))
        return int(rng.integers(-2, 6)) if rng.random() < 0.5 else int(rng.integers(0, 2**40))
    return random_message(getattr(msgs, typename.rsplit(".", 1)[-1]), rng, bad, depth + 1)


def _frame(msg: msgs.camera_rgbd_t, rng: np.random.Generator, bad: float) -> None:
    msg.width, msg.height = int(rng.integers(0, 4)), int(rng.integers(0, 4))
    if bad:
        msg.fx, msg.fy, msg.depth_scale = (float(rng.choice([500.0, 0.0, -1.0, 1e-3])) for _ in range(3))
    pixels = msg.width * msg.height
    msg.depth = bytes(2 * pixels if rng.random() < 0.8 else int(rng.integers(0, 10)))
    msg.color = bytes(3 * pixels if rng.random() < 0.8 else int(rng.integers(0, 10)))
    msg.depth_size, msg.color_size = len(msg.depth), len(msg.color)
    if rng.random() < 0.05:
        msg.depth_size += 1


def _bins(msg: msgs.neural_bins_t, rng: np.random.Generator) -> None:
    msg.num_channels = int(rng.integers(0, 6))
    msg.bin_width_us = int(rng.choice([30000, 20000, 0, -1]))
    n = msg.num_channels if rng.random() < 0.9 else int(rng.integers(0, 6))
    low = -3 if rng.random() < 0.3 else 0
    counts = rng.integers(low, 300, n) if rng.random() < 0.9 else rng.choice([-32768, -1, 0, 255, 256, 32767], n)
    msg.counts = counts.astype("<i2").tobytes()
    msg.counts_size = len(msg.counts)
    if rng.random() < 0.05:
        msg.counts_size += 1


def verdict(check: Callable, msg) -> tuple:
    """What a validation makes of a message: passed, refused with its reason, or another exception."""
    try:
        check(msg)
    except InvalidMessage as exc:
        return ("refused", exc.reason)
    except Exception as exc:  # noqa: BLE001 - a value that is not a number: both must fail alike
        return ("error", type(exc).__name__)
    return ("passed",)


def decoded(msg):
    """The message as it arrives over the bus, or None if it cannot be encoded."""
    try:
        data = codec(type(msg)).encode(msg)
    except Exception:  # noqa: BLE001 - wrong lengths, out-of-range integers, numpy arrays of floats
        return None
    return codec(type(msg)).decode(data)


@pytest.mark.parametrize("msg_type", TYPES, ids=lambda t: t.__name__)
def test_random_messages_get_the_reference_verdict(msg_type):
    rng = np.random.default_rng(list(map(ord, msg_type.__name__)))
    outcomes = set()
    for i in range(1500):
        msg = random_message(msg_type, rng, bad=(0.0, 0.005, 0.02, 0.1)[i % 4])
        expected = verdict(reference, msg)
        assert verdict(validate, msg) == expected, (msg_type.__name__, i, expected)
        wire = decoded(msg)
        if wire is not None:
            assert verdict(validate, wire) == verdict(reference, wire), (msg_type.__name__, i)
        outcomes.add(expected)
    assert ("passed",) in outcomes
    if msg_type not in (msgs.sim_event_t, msgs.reject_count_t):  # nothing of theirs can be wrong
        assert any(o[0] == "refused" for o in outcomes)


def _with(msg_type, **fields):
    msg = msg_type()
    for name, value in fields.items():
        setattr(msg, name, value)
    return msg


EDGES = [
    _with(msgs.wam_ft_t, force=(1e308, 1e308, 1e308), torque=(1e308, 0.0, 0.0)),  # the sum overflows
    _with(msgs.wam_ft_t, force=(-1e308, -1e308, 0.0), torque=[math.inf, 0.0, 0.0]),
    _with(msgs.wam_ft_t, force=(math.inf, -math.inf, 0.0)),  # fsum raises
    _with(msgs.wam_ft_t, force=(0.0, 0.0, 0.0), torque=(math.inf, -math.inf, math.nan)),
    _with(msgs.wam_ft_t, force=(-0.0, -0.0, -0.0), torque=(5e-324, -5e-324, 0.0)),
    _with(msgs.wam_ft_t, force=np.array([1.0, np.nan, 0.0]), torque=np.zeros(3)),
    _with(msgs.wam_ft_t, force=np.array([1e308, 1e308, 0.0]), torque=np.full(3, 1e308)),
    _with(msgs.wam_ft_t, force=(10**400, 0, 0)),  # an int too large for a float
    _with(msgs.wam_ft_t, force=(None, 0.0, 0.0)),
    _with(msgs.wam_ft_t, force=("1", 0.0, 0.0)),
    _with(msgs.wam_ft_t, force=(True, False, 1)),
    _with(msgs.wam_ft_t, force=np.array([1, 2, 3], dtype=np.int16), torque=np.ones(3, dtype=np.float32)),
    _with(msgs.wam_ft_t, force=(0.0,), torque=()),  # wrong fixed lengths: the codec's concern
    _with(msgs.wam_state_t, position=[1e308] * 7, velocity=[1e308] * 7, torque=[-1e308] * 7, safety=0),
    _with(msgs.wam_state_t, position=[0.0] * 7, velocity=[0.0] * 6 + [math.nan], torque=[math.inf] * 7),
    _with(msgs.wam_state_t, safety=-1),
    _with(msgs.wam_state_t, safety=msgs.wam_state_t.SAFETY_FAULT_TORQUE),
    _with(msgs.hand_state_t, spread=-0.0, inner=[-0.1, 2.543, 0.0], pad_force=[-0.0, 0.0, 0.0, 0.0]),
    _with(msgs.hand_state_t, spread=-0.1 - 1e-12),
    _with(msgs.hand_state_t, inner=[0.0, 2.543 + 1e-12, 0.0]),
    _with(msgs.hand_state_t, inner=[], pad_force=[]),
    _with(msgs.hand_state_t, pad_force=[0.0, 0.0, 0.0, -5e-324]),
    _with(msgs.hand_state_t, inner=np.array([0.1, 0.2, 3.0])),
    _with(msgs.hand_state_t, outer=[math.nan] * 3, inner=[9.0] * 3),  # structure before the rule
    _with(msgs.hand_command_t, mode=[2, 2, 2, 2], value=[0.0, 2.443, 2.443, math.pi], max_effort=[0.0, 1.0] * 2),
    _with(msgs.hand_command_t, mode=[2, 9, 2, 2], value=[3.0, 0, 0, 0]),  # first motor's reason first
    _with(msgs.hand_command_t, mode=[9, 2, 2, 2], value=[3.0, 0, 0, 0]),
    _with(msgs.hand_command_t, mode=[1, 1, 1, 1], value=[-10.0, 10.0, 0.0, 10.0 + 1e-12]),
    _with(msgs.hand_command_t, mode=[0, 0, 0, 0], value=[99.0] * 4, max_effort=[-0.0, 1.0, 0.5, 1.0 + 1e-16]),
    _with(msgs.hand_command_t, mode=[0, 0], value=[99.0], max_effort=[]),
    _with(msgs.hand_command_t, max_effort=[0.5, 0.5, 0.5, -1e-300]),
    _with(msgs.user_command_t, velocity=(2.0, 0.0, 0.0), grasp_velocity=-1.0),
    _with(msgs.user_command_t, velocity=(2.0, 1e-8, 0.0)),
    _with(msgs.user_command_t, velocity=(1e308, 1e308, 0.0)),  # hypot does not overflow to pass
    _with(msgs.user_command_t, velocity=(0.0, 0.0, 0.0), grasp_velocity=math.nan),
    _with(msgs.servo_target_t, translation_mode=2, rotation_mode=2, orientation=(0.0, 0.0, 0.0, 1.0009),
          max_linear_speed=0.1, max_angular_speed=0.1),
    _with(msgs.servo_target_t, rotation_mode=2, orientation=(0.0, 0.0, 0.0, 1.0011), max_angular_speed=0.1),
    _with(msgs.servo_target_t, rotation_mode=2, orientation=(0.0, 0.0, 0.0, 1.0), max_angular_speed=-0.0),
    _with(msgs.servo_target_t, hand_mode=2, hand_preset=(0.0, 2.443, 2.443, math.pi)),
    _with(msgs.servo_target_t, hand_mode=2, hand_preset=(0.0, 2.443, 2.443, math.pi + 1e-12)),
    _with(msgs.servo_target_t, hand_mode=2, hand_preset=(-0.0,)),
    _with(msgs.servo_target_t, angular_velocity=(2 * math.pi, 0.0, 0.0), hand_velocity=1.0, squeeze=1.0),
    _with(msgs.servo_target_t, hand_mode=4),
    _with(msgs.servo_target_t, translation_mode=2, max_linear_speed=0.1, position=(0.0, 0.9, 1.2)),  # 1.5 m
    _with(msgs.servo_target_t, translation_mode=2, max_linear_speed=0.1, position=(0.0, 0.9, 1.2 + 1e-9)),
    _with(msgs.servo_target_t, translation_mode=2, max_linear_speed=0.1, position=(1e308, 1e308, 0.0)),
    _with(msgs.servo_target_t, position=(5.0, 0.0, 0.0)),  # not a pose: the position is not used
    _with(msgs.neural_bins_t, num_channels=2, bin_width_us=1, counts_size=4, counts=b"\xff\x7f\x00\x80"),
    _with(msgs.neural_bins_t, num_channels=2, bin_width_us=1, counts_size=4, counts=b"\xff\x7f\xff\x7f"),
    _with(msgs.neural_bins_t, num_channels=1, bin_width_us=1, counts_size=2, counts=bytearray(b"\x00\xff")),
    _with(msgs.neural_bins_t, num_channels=1, bin_width_us=1, counts_size=2, counts=memoryview(b"\x80\x00")),
    _with(msgs.neural_bins_t, num_channels=1, bin_width_us=1, counts_size=2,
          counts=np.array([-1], dtype="<i2")),
    _with(msgs.heartbeat_t, name="x", num_metrics=2, metric_names=["a", "b"], metric_values=[1e308, 1e308]),
    _with(msgs.heartbeat_t, name="x", uptime_s=math.inf, num_metrics=1, metric_names=["a"],
          metric_values=[math.nan]),
    _with(msgs.heartbeat_t, name="x", num_tasks=1, tasks=[_with(msgs.task_stats_t, target_hz=math.nan)]),
    _with(msgs.heartbeat_t, name="", num_tasks=1, tasks=[_with(msgs.task_stats_t, name="")]),
    _with(msgs.assist_status_t, num_goals=2, goal_track_id=[1, 2], goal_probability=[0.5, 0.5 + 1e-7]),
    _with(msgs.sim_truth_t, num_objects=1, objects=[_with(msgs.sim_object_t, orientation=[0.0] * 4)]),
    _with(msgs.objects_t, num_objects=2, objects=[_with(msgs.detected_object_t, type="a", orientation=(0, 0, 0, 1),
                                                        score=s) for s in (0.5, math.nan)]),
]


@pytest.mark.parametrize("msg", EDGES, ids=lambda m: type(m).__name__)
def test_edge_cases_get_the_reference_verdict(msg):
    assert verdict(validate, msg) == verdict(reference, msg)
