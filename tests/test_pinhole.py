import math

import pytest

from ait.pinhole import Intrinsics


def test_intrinsics_from_the_field_of_view():
    k = Intrinsics.from_fov(320, 240, math.radians(45))
    assert k.fy == k.fx == pytest.approx(120 / math.tan(math.radians(22.5)))
    assert (k.cx, k.cy) == (159.5, 119.5), "the centre between pixels 159 and 160, 119 and 120"
