"""Workspace box, joint range, speed and acceleration limits."""

import numpy as np

from services.servo.limits import (
    box_scale,
    braking_speed,
    clip_to_box,
    clip_to_joint_range,
    joint_velocities_in_range,
    limit_acceleration,
    scale_to_speed_limits,
)

LOWER, UPPER = np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])


def test_braking_speed_stops_on_the_boundary_and_returns_from_beyond():
    np.testing.assert_allclose([braking_speed(d, 1.0, 5.0) for d in (0.02, 0.0, -0.01)], [0.2, 0.0, -0.05])


def test_outward_motion_is_cut_at_a_face_and_inward_motion_kept():
    on_face = np.array([1.0, 0.5, 0.5])
    np.testing.assert_allclose(clip_to_box(on_face, np.array([0.3, 0.1, -0.2]), LOWER, UPPER, 1.0, 5.0),
                               [0.0, 0.1, -0.2])
    np.testing.assert_allclose(clip_to_box(on_face, np.array([-0.3, 0.0, 0.0]), LOWER, UPPER, 1.0, 5.0),
                               [-0.3, 0.0, 0.0])


def test_a_corner_stops_every_outward_axis():
    corner = np.array([0.0, 1.0, 0.0])
    np.testing.assert_allclose(clip_to_box(corner, np.array([-0.1, 0.1, -0.1]), LOWER, UPPER, 1.0, 5.0), 0.0)
    np.testing.assert_allclose(clip_to_box(corner, np.array([0.1, -0.1, 0.1]), LOWER, UPPER, 1.0, 5.0),
                               [0.1, -0.1, 0.1])


def test_near_a_face_the_approach_is_slowed_to_the_braking_speed():
    near = np.array([0.5, 0.5, 0.98])
    np.testing.assert_allclose(clip_to_box(near, np.array([0.0, 0.0, 0.5]), LOWER, UPPER, 1.0, 5.0),
                               [0.0, 0.0, 0.2])


def test_outside_the_box_the_point_is_sent_back():
    outside = np.array([0.5, 0.5, -0.01])
    np.testing.assert_allclose(clip_to_box(outside, np.zeros(3), LOWER, UPPER, 1.0, 5.0), [0.0, 0.0, 0.05])


def test_joints_brake_toward_their_limits():
    q = np.array([0.98, 0.0])
    qd = clip_to_joint_range(q, np.array([1.0, -3.0]), np.array([-1.0, -1.0]), np.array([1.0, 1.0]),
                             np.array([1.0, 2.0]), 5.0)
    np.testing.assert_allclose(qd, [0.2, -2.0])


# a 2-D task on three joints: joints 1 and 2 both move the first axis, joint 3 the second
JAC, RANGE = np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), (-np.ones(3), np.ones(3), np.ones(3), 5.0)


def in_range(q, twist, damping=1e-9):
    return joint_velocities_in_range(JAC, np.array(twist), np.ones(2), damping, np.zeros(3), np.array(q), *RANGE)


def test_a_joint_braked_at_its_limit_leaves_the_task_to_the_others():
    np.testing.assert_allclose(in_range([0.0, 0.0, 0.0], [1.0, 0.0]), [0.5, 0.5, 0.0], atol=1e-8)  # least norm
    # joint 1 on its upper limit: braking speed 0; clipping alone would leave (0, 0.5, 0), half the motion
    np.testing.assert_allclose(in_range([1.0, 0.0, 0.0], [1.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-8)
    # joint 2 also near its limit: at most sqrt(2 x 1 x 0.125) = 0.5, and joint 3 cannot help
    np.testing.assert_allclose(in_range([1.0, 0.875, 0.0], [1.0, 0.0], damping=1e-3), [0.0, 0.5, 0.0], atol=1e-6)
    np.testing.assert_allclose(in_range([1.0, 0.0, 0.0], [0.0, -0.5]), [0.0, 0.0, -0.5], atol=1e-8), "none braked"


def test_the_box_guard_slows_only_what_would_carry_the_point_past_its_tolerance():
    near_top = np.array([0.5, 0.5, 0.98])
    assert np.isclose(box_scale(near_top, np.array([0.0, 0.0, 0.4]), LOWER, UPPER, 1.0, 0.0), 0.5)  # sqrt(2 x 0.02)
    assert np.isclose(box_scale(near_top, np.array([0.0, 0.0, 0.4]), LOWER, UPPER, 1.0, 0.005), np.sqrt(0.05) / 0.4)
    on_face = np.array([0.5, 0.5, 1.0])
    assert box_scale(on_face, np.array([0.3, 0.0, 0.01]), LOWER, UPPER, 1.0, 0.002) == 1.0, "slides, drifting 1 cm/s"
    assert np.isclose(box_scale(on_face, np.array([0.3, 0.0, 0.1]), LOWER, UPPER, 1.0, 0.002), np.sqrt(0.004) / 0.1)
    beyond = np.array([0.5, -0.01, 0.5])
    assert box_scale(beyond, np.array([0.1, -0.01, 0.0]), LOWER, UPPER, 1.0, 0.002) == 0.0, "no farther out"
    assert box_scale(beyond, np.array([0.1, 0.01, 0.0]), LOWER, UPPER, 1.0, 0.002) == 1.0, "back in"


def test_speeds_are_scaled_as_a_whole():
    np.testing.assert_allclose(scale_to_speed_limits(np.array([2.0, 1.0]), np.array([1.0, 10.0])), [1.0, 0.5])
    np.testing.assert_allclose(scale_to_speed_limits(np.array([0.5, 1.0]), np.array([1.0, 10.0])), [0.5, 1.0])


def test_acceleration_is_limited_per_joint():
    np.testing.assert_allclose(limit_acceleration(np.array([1.0, 0.0]), np.array([0.0, 0.001]),
                                                  np.array([10.0, 10.0]), 0.002), [0.02, 0.0])
