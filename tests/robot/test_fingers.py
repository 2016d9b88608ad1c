"""The preshaped fingers' points against the hand's geometry worked out by hand (wam7_bh8.yaml:
inner joints 7.5 cm above the hand frame and 5 cm out from the spread axes, which sit 2.5 cm either
side of the centre for F1 and F2; links of 7 and 5 cm; the outer link pre-bent 0.733 rad and
following the inner one at a third; the grasp frame 12 cm above the hand frame)."""

import numpy as np
import pytest

from ait.robot.description import load_description
from ait.robot.fingers import POINTS_PER_LINK, preshape_points

DESCRIPTION = load_description()
PREBEND = 0.7330382858376184


def finger(points: np.ndarray, n: int) -> np.ndarray:
    """F``n``'s points: the inner link's, then the outer link's, joint first."""
    per_finger = 2 * POINTS_PER_LINK
    return points[(n - 1) * per_finger:n * per_finger]


def test_the_thumb_closes_from_flat_toward_the_palm_normal_with_its_outer_link_following():
    theta = 0.6
    thumb = finger(preshape_points(DESCRIPTION, (0.0, 0.0, theta), 0.0), 3)
    # the thumb points along +y of the hand frame; closing tips it toward +z (out of the palm)
    inner_end = np.array([0.0, 0.05 + 0.07 * np.cos(theta), 0.075 + 0.07 * np.sin(theta) - 0.12])
    phi = theta + PREBEND + theta / 3
    tip = inner_end + 0.05 * np.array([0.0, np.cos(phi), np.sin(phi)])
    np.testing.assert_allclose(thumb[0], [0.0, 0.05, 0.075 - 0.12], atol=1e-12)
    np.testing.assert_allclose(thumb[POINTS_PER_LINK - 1], inner_end, atol=1e-12)
    np.testing.assert_allclose(thumb[-1], tip, atol=1e-12)
    assert tip == pytest.approx([0.0, 0.10966, 0.04448], abs=1e-5)


def test_a_pinch_turns_f1_and_f2_to_face_each_other_across_the_palm():
    """Spread pi/2: F1 and F2 point along -x and +x of the hand frame, the 2.5 cm cube's pinch
    reaching 13.5 cm either way and 4.5 cm beyond the grasp frame."""
    points = preshape_points(DESCRIPTION, (0.6, 0.6, 0.0), np.pi / 2)
    f1, f2 = finger(points, 1), finger(points, 2)
    np.testing.assert_allclose(f1[0], [-0.075, 0.0, -0.045], atol=1e-12)
    np.testing.assert_allclose(f2[0], [0.075, 0.0, -0.045], atol=1e-12)
    np.testing.assert_allclose(f1[:, [0, 2]], f2[:, [0, 2]] * [-1, 1], atol=1e-12)  # mirror images
    np.testing.assert_allclose(f1[:, 1], 0.0, atol=1e-12)
    assert f2[-1, 0] == pytest.approx(0.075 + 0.07 * np.cos(0.6) + 0.05 * np.cos(0.8 + PREBEND))


def test_at_zero_spread_f1_and_f2_lie_side_by_side_opposite_the_thumb():
    points = preshape_points(DESCRIPTION, (0.0, 0.0, 0.0), 0.0)
    np.testing.assert_allclose(finger(points, 1)[0], [-0.025, -0.05, -0.045], atol=1e-12)
    np.testing.assert_allclose(finger(points, 2)[0], [0.025, -0.05, -0.045], atol=1e-12)
    # flat: the inner link runs out along -y, the outer bent up by the pre-bend alone
    tip = [0.025, -0.12 - 0.05 * np.cos(PREBEND), -0.045 + 0.05 * np.sin(PREBEND)]
    np.testing.assert_allclose(finger(points, 2)[-1], tip, atol=1e-12)

