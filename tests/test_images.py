"""CAMERA_RGBD's images encoded and decoded: depth losslessly, colour raw, PNG or JPEG; and data that
is not the image its frame says is refused, a crafted stream included."""

import zlib

import numpy as np
import pytest

from ait import msgs
from ait.images import ImageError, decode_color, decode_depth, encode_color, encode_depth

F = msgs.camera_rgbd_t
RNG = np.random.default_rng(3)
DEPTH = RNG.integers(0, 4000, size=(24, 32)).astype(np.uint16)
RGB = np.zeros((24, 32, 3), np.uint8)
RGB[:, 16:] = (200, 40, 10)  # two flat colours, as a rendered scene has


@pytest.mark.parametrize("encoding", [F.DEPTH_RAW, F.DEPTH_ZLIB])
def test_depth_comes_back_exactly(encoding):
    assert np.array_equal(decode_depth(encode_depth(DEPTH, encoding), encoding, 32, 24), DEPTH)


def test_deflated_depth_is_smaller_for_a_smooth_scene():
    smooth = np.full((240, 320), 1500, np.uint16)
    assert len(encode_depth(smooth, F.DEPTH_ZLIB)) < len(encode_depth(smooth, F.DEPTH_RAW)) / 50


@pytest.mark.parametrize("encoding", [F.COLOR_RAW, F.COLOR_PNG])
def test_lossless_colour_comes_back_exactly(encoding):
    assert np.array_equal(decode_color(encode_color(RGB, encoding), encoding, 32, 24), RGB)


def test_jpeg_colour_comes_back_close():
    back = decode_color(encode_color(RGB, F.COLOR_JPEG, jpeg_quality=90), F.COLOR_JPEG, 32, 24)
    assert np.abs(back.astype(int) - RGB).mean() < 3


@pytest.mark.parametrize("data, encoding, reason", [
    (b"\x00" * 10, F.DEPTH_RAW, "depth has 10 bytes; a 32x24 uint16 image has 1536"),
    (b"not deflated", F.DEPTH_ZLIB, "depth does not inflate"),
    (zlib.compress(bytes(1535)), F.DEPTH_ZLIB, "depth has 1535 bytes"),
    (zlib.compress(bytes(10_000_000)), F.DEPTH_ZLIB, "inflates to more or less than the 1536 bytes"),
    (b"", 5, "unknown depth encoding 5"),
])
def test_depth_that_is_not_the_frames_image_is_refused(data, encoding, reason):
    with pytest.raises(ImageError, match=reason):
        decode_depth(data, encoding, 32, 24)


@pytest.mark.parametrize("data, encoding, reason", [
    (b"\x00" * 10, F.COLOR_RAW, "color has 10 bytes"),
    (b"not a jpeg", F.COLOR_JPEG, "color does not decode"),
    (encode_color(RGB[:12], F.COLOR_PNG), F.COLOR_PNG, "color is 32x12, the frame says 32x24"),
    (b"", 9, "unknown color encoding 9"),
])
def test_colour_that_is_not_the_frames_image_is_refused(data, encoding, reason):
    with pytest.raises(ImageError, match=reason):
        decode_color(data, encoding, 32, 24)
