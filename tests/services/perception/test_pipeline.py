"""Whole frames: objects found and recognised where they are, none on the robot or on an empty table,
objects of no known type left unknown, stages timed."""

import itertools

import numpy as np
import pytest

from services.camera.mirror import HandAngles, ObjectPose
from services.perception.pipeline import STAGES, perceive
from services.perception.templates import TemplateParams, load_templates
from tests.fixtures.ik import grasp_ik, palm_down_at
from tests.services.perception.conftest import CUBE_75MM_HALF_M, DESCRIPTION, NEUTRAL_RAD, TABLE, cube, joint_angles

PRESHAPED = HandAngles(0.0, (0.9, 0.9, 0.9), (0.3, 0.3, 0.3))


def ticks():
    """A clock that advances one second per reading."""
    return itertools.count().__next__


@pytest.mark.parametrize("noise", [False, True])
def test_two_cubes_10_cm_apart_are_two_candidates_recognised_where_they_stand(camera, robot_filter, noise):
    truth_xy = [(0.5, 0.05), (0.5, -0.05)]
    frame = camera.frame([TABLE, *(cube(f"cube{i}", x, y) for i, (x, y) in enumerate(truth_xy))], noise=noise)
    result = perceive(frame, joint_angles(), robot_filter, ticks())
    assert len(result.candidates) == 2
    found_xy = sorted((c.centre_m[:2] for c in result.candidates), key=lambda xy: -xy[1])
    for xy, truth in zip(found_xy, truth_xy):
        assert np.linalg.norm(xy - truth) < 0.01
    assert [c.height_m for c in result.candidates] == pytest.approx([2 * CUBE_75MM_HALF_M] * 2, abs=0.01)
    assert [d.type for d in result.detections] == ["cube_75mm"] * 2 and result.unknown == []
    detected = sorted((d.position_m for d in result.detections), key=lambda p: -p[1])
    assert np.array(detected) == pytest.approx(np.array([(*xy, CUBE_75MM_HALF_M) for xy in truth_xy]), abs=0.01)


def test_an_empty_table_gives_no_candidates_and_each_stage_is_timed(camera, robot_filter):
    result = perceive(camera.frame([TABLE]), joint_angles(), robot_filter, ticks())
    assert result.candidates == result.detections == result.unknown == []
    assert result.stage_s == dict.fromkeys(STAGES, 1)


@pytest.mark.parametrize("error_deg", [0.0, 1.0, -1.0])
def test_with_the_hand_at_a_cube_only_the_cube_is_a_candidate_and_recognised(camera, robot_filter, error_deg):
    cube_xy = np.array([0.5, 0.1])
    at_cube = grasp_ik(DESCRIPTION, palm_down_at([*cube_xy, 2 * CUBE_75MM_HALF_M]), NEUTRAL_RAD)
    signs = np.random.default_rng(1).choice([-1.0, 1.0], 7)
    frame = camera.frame([TABLE, cube("cube", *cube_xy)], at_cube + np.radians(error_deg) * signs, PRESHAPED)
    result = perceive(frame, joint_angles(at_cube, PRESHAPED), robot_filter, ticks())
    [found] = result.candidates
    assert np.linalg.norm(found.centre_m[:2] - cube_xy) < 0.03, "the hand hides part of the cube's top"
    assert found.height_m == pytest.approx(2 * CUBE_75MM_HALF_M, abs=0.01)
    [detection] = result.detections
    assert detection.type == "cube_75mm"
    assert np.linalg.norm(detection.position_m[:2] - cube_xy) < 0.01, "the model fits what the hand leaves"


def test_an_object_beside_the_hand_is_recognised(camera, robot_filter):
    at_cube = grasp_ik(DESCRIPTION, palm_down_at([0.5, 0.1, 2 * CUBE_75MM_HALF_M]), NEUTRAL_RAD)
    ball = ObjectPose("ball", "ball_75mm", (0.6, 0.05, 0.0375), (0.0, 0.0, 0.0, 1.0))  # 4 cm from the fingers
    frame = camera.frame([TABLE, cube("cube", 0.5, 0.1), ball], at_cube, PRESHAPED)
    result = perceive(frame, joint_angles(at_cube, PRESHAPED), robot_filter, ticks())
    assert sorted(d.type for d in result.detections) == ["ball_75mm", "cube_75mm"]
    [found] = [d for d in result.detections if d.type == "ball_75mm"]
    assert found.position_m == pytest.approx(ball.position_m, abs=0.01)


@pytest.mark.parametrize("type_name, height_m", [("ball_75mm", 0.0375), ("soda_can", 0.061)])
def test_an_object_of_no_known_type_is_unknown_not_forced_to_one(camera, robot_filter, type_name, height_m):
    cubes = load_templates(params=TemplateParams(types=("cube_50mm", "cube_75mm", "cube_100mm")))
    frame = camera.frame([TABLE, cube("cube", 0.5, 0.05), ObjectPose("other", type_name, (0.5, -0.15, height_m),
                                                                       (0.0, 0.0, 0.0, 1.0))])
    result = perceive(frame, joint_angles(), robot_filter, ticks(), templates=cubes)
    assert [d.type for d in result.detections] == ["cube_75mm"]
    [unknown] = result.unknown
    assert unknown.centre_m[:2] == pytest.approx([0.5, -0.15], abs=0.01)


def test_a_frame_gives_the_same_objects_bit_for_bit_every_time(camera, robot_filter):
    """open3d's RANSAC and ICP, on several threads, joined the threads' results in the order they
    finished: the same frame gave another plane and other poses now and then, and lockstep runs
    with vision diverged. A frame's result must be a function of the frame."""
    frame = camera.frame([TABLE, cube("cube0", 0.5, 0.05), cube("cube1", 0.45, -0.1)], noise=True)
    results = {tuple((d.type, np.asarray(d.position_m).tobytes(), np.asarray(d.orientation_xyzw).tobytes(), d.score)
                     for d in perceive(frame, joint_angles(), robot_filter, ticks()).detections)
               for _ in range(12)}
    assert len(results) == 1
