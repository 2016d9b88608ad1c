"""The subject's misjudged depth, against hand-computed points."""

import numpy as np
import pytest

from services.subject.sight import misjudged


def test_the_hand_seems_farther_along_the_line_of_sight_by_the_error():
    # seat 1 m to the left (+y) and 0.4 m up: the line of sight to the hand is (0, -0.6, -0.8) per m
    seen = misjudged(np.array([0.5, 0.2, 0.0]), np.array([0.5, 0.8, 0.8]), 0.05)
    assert seen == pytest.approx([0.5, 0.2 - 0.03, -0.04])


def test_a_negative_error_brings_it_nearer_and_none_leaves_it():
    hand, seat = np.array([0.3, 0.0, 0.1]), np.array([0.3, 1.0, 0.1])
    assert misjudged(hand, seat, -0.02) == pytest.approx([0.3, 0.02, 0.1])
    assert misjudged(hand, seat, 0.0) == pytest.approx(hand)
