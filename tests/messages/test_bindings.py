"""The committed bindings are what lcm-gen makes of messages/, and every type round-trips."""

import filecmp

import numpy as np
import pytest

from ait import msgs
from ait.contract import CHANNELS
from ait.tools.msggen import LCM_PACKAGE, REPO, generate_python, message_files

TYPES = [getattr(msgs, path.stem) for path in message_files()]


def test_committed_bindings_match_a_fresh_generation(tmp_path):
    fresh = generate_python(tmp_path)
    committed = REPO / "ait" / LCM_PACKAGE
    comparison = filecmp.dircmp(fresh, committed, ignore=["__pycache__"])
    stale = comparison.diff_files + comparison.left_only + comparison.right_only
    assert not stale, f"ait/msgs is stale ({stale}): run `ait msgs` and commit the result"


def test_every_channel_type_is_a_message_type_and_every_top_level_type_has_a_channel():
    nested = {msgs.sim_object_t, msgs.detected_object_t, msgs.task_stats_t, msgs.reject_count_t}
    assert {c.type for c in CHANNELS.values()} == set(TYPES) - nested


def filled(msg_type, rng: np.random.Generator):
    """An instance with random values in every field, array sizes consistent."""
    msg = msg_type()
    sizes = {dims[0]: int(rng.integers(0, 4)) for dims in msg.__dimensions__ if dims and isinstance(dims[0], str)}
    for name, typename, dims in zip(msg.__slots__, msg.__typenames__, msg.__dimensions__):
        if name in sizes:
            setattr(msg, name, sizes[name])
            continue
        count = None if dims is None else sizes.get(dims[0], dims[0])
        setattr(msg, name, _value(typename, count, rng))
    return msg


def _value(typename: str, count: int | None, rng: np.random.Generator):
    if count is not None and typename == "byte":
        return rng.bytes(count)
    if count is not None:
        return [_value(typename, None, rng) for _ in range(count)]
    if typename in ("double", "float"):
        return float(rng.normal())
    if typename == "boolean":
        return bool(rng.integers(2))
    if typename == "string":
        return f"s{int(rng.integers(1000))}"
    if typename.endswith("_t") and typename.startswith("int"):
        bits = int(typename[3:-2])
        return int(rng.integers(-(2 ** (bits - 1)), 2 ** (bits - 1)))
    return filled(getattr(msgs, typename.rpartition(".")[2]), rng)


def _fields(msg) -> dict:
    out = {}
    for name in msg.__slots__:
        value = getattr(msg, name)
        if isinstance(value, (list, tuple)) and value and hasattr(value[0], "__slots__"):
            value = [_fields(v) for v in value]
        elif hasattr(value, "__slots__"):
            value = _fields(value)
        elif isinstance(value, (list, tuple)):
            value = list(value)
        out[name] = value
    return out


@pytest.mark.parametrize("msg_type", TYPES, ids=lambda t: t.__name__)
def test_round_trip(msg_type):
    rng = np.random.default_rng(11)
    for _ in range(5):
        original = filled(msg_type, rng)
        decoded = msg_type.decode(original.encode())
        assert _fields(decoded) == _fields(original)
