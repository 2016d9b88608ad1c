"""CAMERA_RGBD's images as bytes and back: depth losslessly (16-bit units, raw or deflated), colour
raw, as JPEG or as PNG; shared by the camera, which encodes its frames, and by whatever reads them
(perception, tools).

Raw frames at 320x240 are 384 kB, 3.8 MB/s at 10 Hz, most of a log; deflated depth and JPEG colour
are about 33 kB (measured on the rig's frames: depth 25 kB in 1.4 ms, colour 8 kB in 0.4 ms).
"""

import io
import zlib

import numpy as np
from PIL import Image

from ait import msgs

Frame = msgs.camera_rgbd_t
DEPTH_ENCODINGS = {"raw": Frame.DEPTH_RAW, "zlib": Frame.DEPTH_ZLIB}
COLOR_ENCODINGS = {"raw": Frame.COLOR_RAW, "jpeg": Frame.COLOR_JPEG, "png": Frame.COLOR_PNG}
ZLIB_LEVEL = 1  # the fastest: level 6 saves 14 % more for five times the time


class ImageError(ValueError):
    """Bytes that are not the image their frame says they are."""


def encode_depth(units: np.ndarray, encoding: int) -> bytes:
    """(height, width) uint16 depth units as the frame carries them."""
    raw = np.ascontiguousarray(units, dtype="<u2").tobytes()
    return zlib.compress(raw, ZLIB_LEVEL) if encoding == Frame.DEPTH_ZLIB else raw


def decode_depth(data: bytes, encoding: int, width: int, height: int) -> np.ndarray:
    """The (height, width) uint16 depth units; refuses data that does not make exactly that image
    (inflating stops at its size, so a crafted stream cannot fill the memory)."""
    size = 2 * width * height
    if encoding == Frame.DEPTH_ZLIB:
        inflate = zlib.decompressobj()
        try:
            raw = inflate.decompress(data, size)
        except zlib.error as exc:
            raise ImageError(f"depth does not inflate: {exc}") from None
        if inflate.unconsumed_tail or not inflate.eof:
            raise ImageError(f"depth inflates to more or less than the {size} bytes of a {width}x{height} image")
    elif encoding == Frame.DEPTH_RAW:
        raw = data
    else:
        raise ImageError(f"unknown depth encoding {encoding}")
    if len(raw) != size:
        raise ImageError(f"depth has {len(raw)} bytes; a {width}x{height} uint16 image has {size}")
    return np.frombuffer(raw, "<u2").reshape(height, width)


def encode_color(rgb: np.ndarray, encoding: int, jpeg_quality: int = 90) -> bytes:
    """(height, width, 3) uint8 RGB as the frame carries it."""
    if encoding == Frame.COLOR_RAW:
        return np.ascontiguousarray(rgb, dtype=np.uint8).tobytes()
    buffer = io.BytesIO()
    if encoding == Frame.COLOR_JPEG:
        Image.fromarray(rgb).save(buffer, "JPEG", quality=jpeg_quality)
    else:
        Image.fromarray(rgb).save(buffer, "PNG", compress_level=ZLIB_LEVEL)
    return buffer.getvalue()


def decode_color(data: bytes, encoding: int, width: int, height: int) -> np.ndarray:
    """The (height, width, 3) uint8 RGB image."""
    if encoding == Frame.COLOR_RAW:
        if len(data) != 3 * width * height:
            raise ImageError(f"color has {len(data)} bytes; a {width}x{height} RGB image has {3 * width * height}")
        return np.frombuffer(data, np.uint8).reshape(height, width, 3)
    if encoding not in (Frame.COLOR_JPEG, Frame.COLOR_PNG):
        raise ImageError(f"unknown color encoding {encoding}")
    try:
        image = Image.open(io.BytesIO(data))
        if image.size != (width, height):
            raise ImageError(f"color is {image.size[0]}x{image.size[1]}, the frame says {width}x{height}")
        return np.asarray(image.convert("RGB"))
    except (OSError, Image.DecompressionBombError) as exc:
        raise ImageError(f"color does not decode: {exc}") from None
