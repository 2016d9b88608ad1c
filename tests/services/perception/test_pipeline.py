"""Whole frames: objects found where they are, none on the robot or on an empty table, stages timed."""

import itertools

import numpy as np
import pytest

from ait.services.camera.mirror import HandAngles
from ait.services.perception.pipeline import STAGES, perceive
from tests.fixtures.ik import grasp_ik, palm_down_at
from tests.services.perception.conftest import CUBE_75MM_HALF_M, DESCRIPTION, NEUTRAL_RAD, TABLE, cube, joint_angles

PRESHAPED = HandAngles(0.0, (0.9, 0.9, 0.9), (0.3, 0.3, 0.3))


def ticks():
    """A clock that advances one second per reading."""
    return itertools.count().__next__


@pytest.mark.parametrize("noise", [False, True])
def test_two_cubes_10_cm_apart_are_two_candidates_where_they_stand(camera, robot_filter, noise):
    truth_xy = [(0.5, 0.05), (0.5, -0.05)]
    frame = camera.frame([TABLE, *(cube(f"cube{i}", x, y) for i, (x, y) in enumerate(truth_xy))], noise=noise)
    found = perceive(frame, joint_angles(), robot_filter, ticks()).candidates
    assert len(found) == 2
    found_xy = sorted((c.centre_m[:2] for c in found), key=lambda xy: -xy[1])
    for xy, truth in zip(found_xy, truth_xy):
        assert np.linalg.norm(xy - truth) < 0.01
    assert [c.height_m for c in found] == pytest.approx([2 * CUBE_75MM_HALF_M] * 2, abs=0.01)


def test_an_empty_table_gives_no_candidates_and_each_stage_is_timed(camera, robot_filter):
    result = perceive(camera.frame([TABLE]), joint_angles(), robot_filter, ticks())
    assert result.candidates == []
    assert result.stage_s == dict.fromkeys(STAGES, 1)


@pytest.mark.parametrize("error_deg", [0.0, 1.0, -1.0])
def test_with_the_hand_at_a_cube_only_the_cube_is_a_candidate(camera, robot_filter, error_deg):
    cube_xy = np.array([0.5, 0.1])
    at_cube = grasp_ik(DESCRIPTION, palm_down_at([*cube_xy, 2 * CUBE_75MM_HALF_M]), NEUTRAL_RAD)
    signs = np.random.default_rng(1).choice([-1.0, 1.0], 7)
    frame = camera.frame([TABLE, cube("cube", *cube_xy)], at_cube + np.radians(error_deg) * signs, PRESHAPED)
    [found] = perceive(frame, joint_angles(at_cube, PRESHAPED), robot_filter, ticks()).candidates
    assert np.linalg.norm(found.centre_m[:2] - cube_xy) < 0.03, "the hand hides part of the cube's top"
    assert found.height_m == pytest.approx(2 * CUBE_75MM_HALF_M, abs=0.01)
