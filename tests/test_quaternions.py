"""The plain-float quaternions against scipy's and against values worked out by hand."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ait import quaternions

ROTATIONS = Rotation.random(200, random_state=4)
HALF_TURNS = Rotation.from_rotvec(np.pi * np.eye(3))  # where trace-based conversions break
YAW_90 = (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5))


def test_multiply_is_composition():
    for a, b in zip(ROTATIONS[:100], ROTATIONS[100:]):
        np.testing.assert_allclose(quaternions.to_matrix(quaternions.multiply(a.as_quat(), b.as_quat())),
                                   (a * b).as_matrix(), atol=1e-12)


def test_two_quarter_turns_make_a_half_turn():
    np.testing.assert_allclose(quaternions.multiply(YAW_90, YAW_90), (0.0, 0.0, 1.0, 0.0), atol=1e-15)


def test_to_matrix_and_back():
    for rotations in (ROTATIONS, HALF_TURNS):
        for rotation in rotations:
            np.testing.assert_allclose(quaternions.to_matrix(rotation.as_quat()), rotation.as_matrix(), atol=1e-12)
            q = quaternions.from_matrix(rotation.as_matrix())
            assert q[3] >= 0
            np.testing.assert_allclose(abs(np.dot(q, rotation.as_quat())), 1.0, atol=1e-12)


def test_a_quarter_turn_by_hand():
    np.testing.assert_allclose(quaternions.to_matrix(YAW_90), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    np.testing.assert_allclose(quaternions.from_matrix(np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])), YAW_90,
                               atol=1e-15)
    assert quaternions.dot(YAW_90, (0.0, 0.0, 0.0, 1.0)) == pytest.approx(math.cos(math.pi / 4))


def test_angle_is_the_relative_rotations_magnitude_either_sign():
    a, b = ROTATIONS[:100], ROTATIONS[100:]
    expected = (a.inv() * b).magnitude()
    for qa, qb, angle in zip(a.as_quat(), b.as_quat(), expected):
        assert quaternions.angle(qa, qb) == quaternions.angle(qa, -qb)
        np.testing.assert_allclose(quaternions.angle(qa, qb), angle, atol=1e-6)


def test_rotation_vector_by_hand():
    np.testing.assert_allclose(quaternions.rotation_vector(YAW_90), (0.0, 0.0, math.pi / 2), atol=1e-15)
    assert quaternions.rotation_vector((0.0, 0.0, 0.0, 1.0)) == (0.0, 0.0, 0.0)
    assert quaternions.rotation_vector((1.0, 0.0, 0.0, 0.0)) == (math.pi, 0.0, 0.0), "a half turn about x"
    minus = tuple(-v for v in YAW_90)
    np.testing.assert_allclose(quaternions.rotation_vector(minus), (0.0, 0.0, math.pi / 2), atol=1e-15)


def test_from_matrix_and_rotation_vector_are_scipys_to_the_bit():
    small = Rotation.from_rotvec(np.random.default_rng(0).normal(size=(100, 3)) * 1e-4)  # the series' side
    for rotations in (ROTATIONS, HALF_TURNS, small):
        for matrix in rotations.as_matrix():
            q, scipys = quaternions.from_matrix(matrix), Rotation.from_matrix(matrix)
            assert q == tuple(scipys.as_quat(canonical=True).tolist())
            assert quaternions.rotation_vector(q) == tuple(scipys.as_rotvec().tolist())
