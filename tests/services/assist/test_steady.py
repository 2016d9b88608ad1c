"""A still object's reports averaged, a moved one followed at once."""

import numpy as np
import pytest

from services.assist.autonomy import SeenObject
from services.assist.steady import SteadyObjects

UPRIGHT = np.array([0.0, 0.0, 0.0, 1.0])


def seen(track: int, x: float, y: float = 0.0) -> SeenObject:
    return SeenObject(track, "cube_25mm", np.array([x, y, 0.0125]), UPRIGHT)


def test_a_still_objects_reports_are_averaged_over_the_window():
    steady = SteadyObjects(window=3, moved_m=0.03)
    xs = [0.500, 0.506, 0.497, 0.503]
    out = [steady.update([seen(1, x)])[0].position_m[0] for x in xs]
    assert out == pytest.approx([0.500, 0.503, 0.501, (0.506 + 0.497 + 0.503) / 3])


def test_noise_falls_by_the_root_of_the_window():
    rng = np.random.default_rng(2)
    steady = SteadyObjects(window=10, moved_m=0.03)
    reports = 0.5 + rng.normal(0.0, 0.005, 4000)
    out = np.array([steady.update([seen(1, x)])[0].position_m[0] for x in reports])
    assert np.std(out[10:]) == pytest.approx(0.005 / np.sqrt(10), rel=0.15)


def test_a_report_beyond_moved_m_starts_again_there():
    steady = SteadyObjects(window=10, moved_m=0.03)
    for _ in range(5):
        steady.update([seen(1, 0.5)])
    assert steady.update([seen(1, 0.52)])[0].position_m[0] == pytest.approx(0.5 + 0.02 / 6), "within: averaged"
    assert steady.update([seen(1, 0.6)])[0].position_m[0] == pytest.approx(0.6), "moved: followed at once"


def test_tracks_are_averaged_apart_and_a_track_no_longer_reported_is_forgotten():
    steady = SteadyObjects(window=10, moved_m=0.03)
    steady.update([seen(1, 0.5), seen(2, 0.3)])
    one, two = steady.update([seen(1, 0.51), seen(2, 0.31)])
    assert (one.position_m[0], two.position_m[0]) == pytest.approx((0.505, 0.305))
    steady.update([seen(2, 0.31)])
    assert steady.update([seen(1, 0.52), seen(2, 0.31)])[0].position_m[0] == pytest.approx(0.52)
    assert one.type == "cube_25mm" and one.track_id == 1 and np.array_equal(one.orientation_xyzw, UPRIGHT)
