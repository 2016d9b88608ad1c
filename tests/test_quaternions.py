"""The numpy quaternions against scipy's."""

import numpy as np
from scipy.spatial.transform import Rotation

from ait import quaternions

ROTATIONS = Rotation.random(200, random_state=4)
HALF_TURNS = Rotation.from_rotvec(np.pi * np.eye(3))  # where trace-based conversions break


def test_multiply_is_composition():
    a, b = ROTATIONS[:100], ROTATIONS[100:]
    np.testing.assert_allclose(quaternions.to_matrix(quaternions.multiply(a.as_quat(), b.as_quat())),
                               (a * b).as_matrix(), atol=1e-12)


def test_to_matrix_and_back():
    for rotations in (ROTATIONS, HALF_TURNS):
        np.testing.assert_allclose(quaternions.to_matrix(rotations.as_quat()), rotations.as_matrix(), atol=1e-12)
        for rotation in rotations:
            q = quaternions.from_matrix(rotation.as_matrix())
            assert q[3] >= 0
            np.testing.assert_allclose(abs(np.dot(q, rotation.as_quat())), 1.0, atol=1e-12)


def test_angle_is_the_relative_rotations_magnitude_either_sign():
    a, b = ROTATIONS[:100], ROTATIONS[100:]
    expected = (a.inv() * b).magnitude()
    for qa, qb, angle in zip(a.as_quat(), b.as_quat(), expected):
        assert quaternions.angle(qa, qb) == quaternions.angle(qa, -qb)
        np.testing.assert_allclose(quaternions.angle(qa, qb), angle, atol=1e-6)
