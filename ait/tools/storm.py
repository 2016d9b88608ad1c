"""Bad messages for every channel of the contract, made from the generated types themselves, for
``ait rig chaos`` to storm a running rig with and for tests of validation.

Malformed ones do not decode as the channel's type: random bytes, a valid message cut short,
another type's message, or the channel's type with a NaN in a floating-point field. Absurd ones
decode and are finite, but no sane publisher sends them: every floating-point field of the message
at 1e12, every string 5,000 characters long. Either kind must be refused by whoever receives it.
"""

from collections.abc import Iterator

import numpy as np

from ait import msgs
from ait.contract import CHANNELS

ABSURD_VALUE = 1e12
ABSURD_STRING = "x" * 5000
_FLOATS = ("double", "float")
_INTEGERS = ("int8_t", "int16_t", "int32_t", "int64_t", "boolean")
KINDS = ("malformed", "absurd")


def _message(msg_type: type):
    """A message of the type with its variable-length arrays one element long, so that every
    kind of field is there to be spoiled."""
    msg = msg_type()
    for name, typename, dims in zip(msg_type.__slots__, msg_type.__typenames__, msg_type.__dimensions__):
        if dims and isinstance(dims[0], str):  # sized by another field
            setattr(msg, dims[0], 1)
            setattr(msg, name, b"\0" if typename == "byte" else [_element(typename)])
    return msg


def _element(typename: str):
    if typename == "string":
        return ""
    if typename in _FLOATS:
        return 0.0
    if typename in _INTEGERS:
        return 0
    return _message(getattr(msgs, typename.rsplit(".", 1)[-1]))


def _float_fields(msg_type: type) -> list[tuple[str, tuple | None]]:
    return [(name, dims) for name, typename, dims in zip(msg_type.__slots__, msg_type.__typenames__,
                                                         msg_type.__dimensions__) if typename in _FLOATS]


def _spoil(msg, value: float):
    """Every floating-point field of ``msg`` (nested ones too) at ``value``, every string absurd."""
    for name, typename in zip(msg.__slots__, msg.__typenames__):
        current = getattr(msg, name)
        many = isinstance(current, list)
        if typename in _FLOATS:
            setattr(msg, name, [value] * len(current) if many else value)
        elif typename == "string":
            setattr(msg, name, [ABSURD_STRING] * len(current) if many else ABSURD_STRING)
        elif "." in typename:
            for nested in current if many else [current]:
                _spoil(nested, value)
    return msg


def malformed(msg_type: type, rng: np.random.Generator) -> bytes:
    """One payload that does not decode as ``msg_type``, or decodes with a NaN in it."""
    kind = int(rng.integers(4 if _float_fields(msg_type) else 3))
    valid = _message(msg_type).encode()
    if kind == 0:
        return rng.bytes(int(rng.integers(0, 256)))
    if kind == 1:
        return valid[:int(rng.integers(0, len(valid)))]
    if kind == 2:
        others = [c.type for c in CHANNELS.values() if c.type is not msg_type]
        return _message(others[int(rng.integers(len(others)))]).encode()
    msg = _message(msg_type)
    name, dims = _float_fields(msg_type)[int(rng.integers(len(_float_fields(msg_type))))]
    setattr(msg, name, [float("nan")] * len(getattr(msg, name)) if dims else float("nan"))
    return msg.encode()


def absurd(msg_type: type) -> bytes:
    """A payload of ``msg_type`` that decodes, finite, with absurd values."""
    return _spoil(_message(msg_type), ABSURD_VALUE).encode()


def storm(kind: str, count: int, rng: np.random.Generator) -> Iterator[tuple[str, bytes]]:
    """``count`` (channel, payload) of ``kind``, round the contract's channels."""
    channels = list(CHANNELS.values())
    for index in range(count):
        channel = channels[index % len(channels)]
        yield channel.name, malformed(channel.type, rng) if kind == "malformed" else absurd(channel.type)
