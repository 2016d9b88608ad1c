"""The plain-float 3-vectors against values worked out by hand, and against numpy to the bit."""

import numpy as np

from services.assist.vectors import difference, distance, dot


def test_by_hand():
    assert dot((1.0, 2.0, 3.0), (4.0, -5.0, 6.0)) == 12.0  # 4 - 10 + 18
    assert difference((1.0, 2.0, 3.0), (0.5, 2.0, -1.0)) == (0.5, 0.0, 4.0)
    assert distance((1.0, 2.0, 3.0), (4.0, 6.0, 3.0)) == 5.0  # a 3-4-5 triangle


def test_the_same_as_numpy_to_the_bit():
    rng = np.random.default_rng(0)
    for a, b in rng.normal(size=(1000, 2, 3)):
        assert dot(a.tolist(), b.tolist()) == float(np.dot(a, b))
        assert distance(a.tolist(), b.tolist()) == float(np.linalg.norm(a - b))
