"""Encoding and decoding of messages, byte for byte as lcm-gen's code, faster where the layout allows.

The generated code packs each group of fields with its own ``struct.pack`` through a BytesIO, and
unpacks them alike: 8 us to encode a WAM_STATE in a 500 Hz loop, mostly Python's overhead. A type
made of integers, doubles, booleans, fixed-size arrays of them and strings has one layout, which its
generated metadata (``__slots__``, ``__typenames__``, ``__dimensions__``) gives: its codec is
compiled from that, once, into straight-line code over prebuilt ``struct.Struct``s, one per run of
fixed fields (a run ends with the length of the string that follows it), and so cannot drift from
the .lcm files. Other types (variable-length arrays, bytes, floats, nested types) keep the
generated code.

A decoder returns None unless the payload is one whole message: its type's fingerprint, then
exactly as many bytes as its encoding. The generated decoders read a string or byte array cut short
without complaint and ignore trailing bytes, so the fallback decodes with one byte more than the
payload, which tells both apart from a whole message, which ends exactly at that byte (re-encoding
to compare would cost as much as the decoding did).
"""

import functools
import struct
from collections.abc import Callable
from dataclasses import dataclass
from io import BytesIO

# struct's codes of the primitives that compiled codecs pack (big-endian, unpadded, as LCM)
_CODES = {"int8_t": "b", "int16_t": "h", "int32_t": "i", "int64_t": "q", "double": "d", "boolean": "b"}


@dataclass(frozen=True)
class Codec:
    encode: Callable[[object], bytes]
    decode: Callable[[bytes], object]  # the message, or None unless the payload is one whole message


@functools.cache
def codec(msg_type: type) -> Codec:
    """The codec of a generated message type: compiled from its layout when it has one, else lcm-gen's."""
    fields = zip(msg_type.__typenames__, msg_type.__dimensions__)
    if all(typename == "string" and dims is None
           or typename in _CODES and (dims is None or len(dims) == 1 and isinstance(dims[0], int))
           for typename, dims in fields):
        return _compiled(msg_type)
    return _generated(msg_type)


def _generated(msg_type: type) -> Codec:
    fingerprint = msg_type._get_packed_fingerprint()

    def decode(data: bytes):
        if data[:8] != fingerprint:
            return None
        buf = BytesIO(data + b"\0")
        buf.seek(8)
        try:
            msg = msg_type._decode_one(buf)
        except Exception:
            return None
        return msg if buf.tell() == len(data) else None

    return Codec(msg_type.encode, decode)


def _compiled(msg_type: type) -> Codec:
    """Writes the type's encode and decode as lcm-gen would with one struct per run, and compiles them.
    They pack and unpack plain values, an array element by element, rather than slices and starred
    arguments, which cost twice as much; an array too short fails with struct's error, as lcm-gen's."""
    env = {"FINGERPRINT": msg_type._get_packed_fingerprint(), "NUL": b"\0", "T": msg_type,
           "new": object.__new__, "error": struct.error}
    encode, parts, decode = [], ["FINGERPRINT"], []
    for i, (fixed, string) in enumerate(_runs(msg_type)):
        layout = struct.Struct(">" + "".join(f"{'' if size is None else size}{_CODES[t]}" for _, t, size in fixed)
                               + ("I" if string else ""))
        env[f"pack{i}"], env[f"unpack{i}"] = layout.pack, layout.unpack_from
        args, targets, assigns = [], [], []  # what is packed; what the unpacking sets, and then
        for name, typename, size in fixed:
            if size is None:
                args.append(f"msg.{name}")
                if typename == "boolean":
                    targets.append(f"x{i}_{len(targets)}")
                    assigns.append(f"msg.{name} = bool({targets[-1]})")
                else:
                    targets.append(f"msg.{name}")
                continue
            encode.append(f"a_{name} = msg.{name}")
            args += [f"a_{name}[{j}]" for j in range(size)]
            items = [f"x{i}_{len(targets) + j}" for j in range(size)]
            targets += items
            if typename == "boolean":
                assigns.append(f"msg.{name} = [{', '.join(f'bool({x})' for x in items)}]")
            else:
                assigns.append(f"msg.{name} = ({', '.join(items)},)")
        if string:
            encode.append(f"s{i} = msg.{string}.encode('utf-8')")
            args.append(f"len(s{i}) + 1")
            targets.append(f"n{i}")
        decode += [f"{', '.join(targets)}, = unpack{i}(data, at)", *assigns, f"at += {layout.size}"]
        if string:
            decode += [f"end = at + n{i}", f"msg.{string} = data[at:end - 1].decode('utf-8', 'replace')",
                       "at = end"]
        parts += [f"pack{i}({', '.join(args)})", *((f"s{i}", "NUL") if string else ())]
    source = "\n".join([
        "def encode(msg):", *(f"    {line}" for line in encode), "    try:",
        f"        return b''.join(({', '.join(parts)}))", "    except IndexError:",
        "        raise error('an array is shorter than its size') from None",
        "def decode(data):", "    if data[:8] != FINGERPRINT:", "        return None",
        "    msg = new(T)", "    at = 8", "    try:", *(f"        {line}" for line in decode),
        "    except error:", "        return None", "    return msg if at == len(data) else None", ""])
    exec(compile(source, f"<codec of {msg_type.__name__}>", "exec"), env)
    return Codec(env["encode"], env["decode"])


def _runs(msg_type: type) -> list[tuple[list[tuple[str, str, int | None]], str | None]]:
    """The fields as runs of fixed ones (name, type, array size or None), each with the string that
    ends it (None for the fixed fields after the last string)."""
    runs, fixed = [], []
    for name, typename, dims in zip(msg_type.__slots__, msg_type.__typenames__, msg_type.__dimensions__):
        if typename == "string":
            runs.append((fixed, name))
            fixed = []
        else:
            fixed.append((name, typename, dims[0] if dims else None))
    if fixed:
        runs.append((fixed, None))
    return runs
