"""The codecs encode every message type byte for byte as lcm-gen's code does, decode to the same
fields, and refuse exactly the payloads that the generated decoder, read whole, refuses."""

import math
import struct
import sys
from io import BytesIO

import numpy as np
import pytest

from ait import msgs
from ait.runtime.codecs import codec
from ait.tools.msggen import message_files

TYPES = [getattr(msgs, path.stem) for path in message_files()]
COMPILED = [t for t in TYPES if codec(t).encode is not t.encode]
DOUBLES = (0.0, -0.0, 1.0, -1.5, math.pi, 5e-324, -5e-324, 2.2250738585072014e-308, sys.float_info.max,
           -sys.float_info.max, math.inf, -math.inf, math.nan)
STRINGS = ("", "a", "WAM_STATE", "über ∆ 😀", "nul\0inside", "x" * 3000)  # the long one last


def random_message(msg_type, rng: np.random.Generator, short_strings: bool = False):
    """Every field random, drawn half the time from its type's edge values; array sizes consistent."""
    msg = msg_type()
    sizes = {dims[0]: int(rng.integers(0, 4)) for dims in msg.__dimensions__ if dims and isinstance(dims[0], str)}
    for name, typename, dims in zip(msg.__slots__, msg.__typenames__, msg.__dimensions__):
        if name in sizes:
            setattr(msg, name, sizes[name])
        elif dims is None:
            setattr(msg, name, _value(typename, rng, short_strings))
        elif typename == "byte":
            setattr(msg, name, rng.bytes(sizes[dims[0]]))
        else:
            setattr(msg, name, [_value(typename, rng, short_strings) for _ in range(sizes.get(dims[0], dims[0]))])
    return msg


def _value(typename: str, rng: np.random.Generator, short_strings: bool):
    edge = rng.random() < 0.5
    if typename == "double":
        return DOUBLES[rng.integers(len(DOUBLES))] if edge else float(rng.normal() * 10.0 ** rng.integers(-5, 6))
    if typename == "boolean":
        return bool(rng.integers(2))
    if typename == "string":
        return STRINGS[rng.integers(len(STRINGS) - short_strings)] if edge else f"s{rng.integers(1000)}"
    if typename.startswith("int"):
        bits = int(typename[3:-2])
        low, high = -(2 ** (bits - 1)), 2 ** (bits - 1) - 1
        return int((low, high, 0, -1)[rng.integers(4)]) if edge else int(rng.integers(low, high, endpoint=True))
    return random_message(getattr(msgs, typename.rpartition(".")[2]), rng, short_strings)


def fields(msg) -> list:
    """Every field's value and type, nested and element by element (repr tells -0.0 and nan apart)."""
    return [(name, _plain(getattr(msg, name))) for name in msg.__slots__]


def _plain(value):
    if hasattr(value, "__slots__"):
        return type(value), fields(value)
    if isinstance(value, (list, tuple)):
        return type(value), [_plain(v) for v in value]
    return type(value), repr(value)


def generated_whole(msg_type, data: bytes):
    """What the runtime decoded before the codecs: the generated decoder's message, or None unless the
    payload has the type's fingerprint and decodes to exactly its length."""
    if data[:8] != msg_type._get_packed_fingerprint():
        return None
    buf = BytesIO(data + b"\0")
    buf.seek(8)
    try:
        msg = msg_type._decode_one(buf)
    except Exception:
        return None
    return msg if buf.tell() == len(data) else None


def test_the_500_hz_types_and_every_other_fixed_layout_get_a_compiled_codec():
    assert {msgs.wam_state_t, msgs.wam_command_t, msgs.wam_ft_t, msgs.hand_state_t, msgs.hand_command_t,
            msgs.user_command_t} <= set(COMPILED)
    assert not {msgs.heartbeat_t, msgs.sim_truth_t, msgs.neural_bins_t, msgs.camera_rgbd_t} & set(COMPILED)


@pytest.mark.parametrize("msg_type", TYPES, ids=lambda t: t.__name__)
def test_encoding_is_byte_for_byte_lcm_gens_and_decoding_gives_its_fields(msg_type):
    rng = np.random.default_rng(5)
    for _ in range(300):
        msg = random_message(msg_type, rng)
        data = codec(msg_type).encode(msg)
        assert data == msg.encode()
        assert fields(codec(msg_type).decode(data)) == fields(msg_type.decode(data))


@pytest.mark.parametrize("msg_type", TYPES, ids=lambda t: t.__name__)
def test_a_payload_is_refused_exactly_when_the_generated_decoder_read_whole_refuses_it(msg_type):
    rng = np.random.default_rng(6)
    for _ in range(10):
        data = random_message(msg_type, rng, short_strings=True).encode()
        bad = [data[:n] for n in range(len(data))] + [data + b"\0", data + bytes(9), b"", b"junk" * 60]
        bad += [bytes([data[0] ^ 1]) + data[1:]]
        for _ in range(100):  # one byte changed: a string's length, a fixed field, the fingerprint
            at = int(rng.integers(len(data)))
            bad.append(data[:at] + bytes([int(rng.integers(256))]) + data[at + 1:])
        for payload in bad:
            expected, got = generated_whole(msg_type, payload), codec(msg_type).decode(payload)
            assert (got is None) == (expected is None), payload
            if got is not None:
                assert fields(got) == fields(expected)


def test_out_of_range_and_short_fields_fail_as_in_lcm_gen_and_long_arrays_are_cut_alike():
    for field, value in (("safety", 128), ("utime", 2 ** 63), ("position", [0.0] * 6), ("velocity", "x" * 7)):
        msg = msgs.wam_state_t()
        setattr(msg, field, value)
        with pytest.raises(struct.error):
            msg.encode()
        with pytest.raises(struct.error):
            codec(msgs.wam_state_t).encode(msg)
    msg = msgs.wam_state_t()
    msg.position, msg.torque = [1.0] * 9, np.arange(7.0)  # more than 7, and numpy's
    msg.utime, msg.safety = np.int64(-3), True
    assert codec(msgs.wam_state_t).encode(msg) == msg.encode()
