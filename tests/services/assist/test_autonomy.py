"""The assistance's decisions without a bus: goals, grasps, arbitration and the hand, cycle by cycle."""

from dataclasses import replace

import numpy as np
import pytest

from ait import msgs, quaternions
from ait.model_library import load_object
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose
from services.assist.autonomy import Autonomy, SeenObject
from services.assist.params import AssistParams

DESCRIPTION = load_description()
NEUTRAL = DESCRIPTION.arm.neutral_rad
LIMITS = DESCRIPTION.arm.position_limits_rad
PALM_DOWN = grasp_pose(DESCRIPTION, NEUTRAL)
DT = 0.02
UPRIGHT = np.array([0.0, 0.0, 0.0, 1.0])


def autonomy(release_area_m=None, **params) -> Autonomy:
    wrist = np.array([0.7071068, 0.7071068, 0.0, 0.0])
    if release_area_m is not None:
        params.update(release_area_lower_m=release_area_m[0], release_area_upper_m=release_area_m[1])
    return Autonomy(AssistParams(**params), DESCRIPTION, wrist, LIMITS[:, 0], LIMITS[:, 1])


def hand_at(position) -> np.ndarray:
    pose = PALM_DOWN.copy()
    pose[:3, 3] = position
    return pose


def cube(track_id: int, x: float, y: float) -> SeenObject:
    return SeenObject(track_id, "cube_75mm", np.array([x, y, 0.0375]), UPRIGHT)


def decide(assist: Autonomy, position, velocity=(0.0, 0.0, 0.0), grasp=0.0, objects=None, holding=False):
    """One cycle as the service runs it: the decision, then the reach checks it left."""
    decision = assist.decide(hand_at(position), NEUTRAL, np.array(velocity), grasp, objects, holding, not holding, DT)
    assist.check_reach()
    return decision


def cycle(assist: Autonomy, pose: np.ndarray, objects):
    decision = assist.decide(pose, NEUTRAL, np.zeros(3), 0.0, objects, False, True, DT)
    assist.check_reach()
    return decision


def settled(assist: Autonomy, pose: np.ndarray, objects):
    """The decision once the reach of what it sees is checked: the second cycle's."""
    cycle(assist, pose, objects)
    return cycle(assist, pose, objects)


def test_without_objects_there_is_no_assistance():
    for objects in (None, []):
        decision = decide(autonomy(), (0.5, 0.0, 0.3), velocity=(0.1, 0.0, 0.0), objects=objects)
        assert decision.position_m is None and decision.alpha == 1.0 and decision.chosen_track_id == -1
        assert decision.hand.state == msgs.assist_status_t.HAND_USER


def test_above_a_cube_the_top_grasp_is_offered_and_alpha_follows_the_progress():
    assist = autonomy(arbitration_slope=10.0, alpha_min=0.2)
    top = 0.0375 + 0.03  # the top grasp: 3 cm above the centre
    decision = settled(assist, hand_at((0.6, 0.0, top + 0.075)), [cube(7, 0.6, 0.0)])  # halfway down its envelope
    assert decision.chosen_track_id == 7 and decision.chosen_grasp.startswith("top")
    assert decision.in_envelope and decision.progress == pytest.approx(0.5)
    assert decision.alpha == pytest.approx(1.0 / (1.0 + np.exp(-5.0 + np.log(4.0))))
    assert decision.hand.state == msgs.assist_status_t.HAND_PRESHAPE
    # D = (1 - alpha) A + alpha U, U = E (a still user): between the hand and the grasp, on the axis
    np.testing.assert_allclose(decision.position_m, [0.6, 0.0, top + decision.alpha * 0.075], atol=1e-9)


def test_the_posterior_picks_the_cube_the_hand_heads_for():
    assist = autonomy()
    objects = [cube(1, 0.6, -0.15), cube(2, 0.6, 0.15)]
    decide(assist, (0.45, 0.0, 0.3), objects=objects)  # S
    decision = decide(assist, (0.5, 0.05, 0.25), velocity=(0.05, 0.05, -0.05), objects=objects)
    assert decision.goal_track_ids == [1, 2] and decision.goal_probabilities[1] > 0.5
    assert decision.chosen_track_id == 2


def test_a_hand_beyond_the_cube_is_led_to_the_far_side_grasp_not_through_the_cube():
    decision = decide(autonomy(), (0.69, 0.0, 0.0375), velocity=(-0.05, 0.0, 0.0), objects=[cube(1, 0.6, 0.0)])
    if decision.position_m is not None:
        assert decision.position_m[0] >= 0.6 - 1e-9, "never pulled backward into the object"


def test_an_unreachable_cube_is_not_assisted_to():
    decision = settled(autonomy(), hand_at((1.6, 0.0, 0.1125)), [cube(1, 1.6, 0.0)])  # 1.6 m away: beyond the WAM
    assert decision.position_m is None and decision.chosen_track_id == 1


def test_holding_an_object_offers_no_goals_and_squeezes():
    decision = decide(autonomy(), (0.6, 0.0, 0.2), grasp=0.3, objects=[cube(1, 0.6, 0.0)], holding=True)
    assert decision.goal_track_ids == [] and decision.position_m is None
    assert decision.hand.state == msgs.assist_status_t.HAND_SQUEEZE


def test_objects_of_unknown_types_and_fixtures_are_no_goals():
    objects = [SeenObject(1, "no_such_type", np.array([0.6, 0.0, 0.05]), UPRIGHT),
               SeenObject(2, "table", np.array([0.6, 0.0, 0.0]), UPRIGHT)]
    assert decide(autonomy(), (0.6, 0.0, 0.2), objects=objects).goal_track_ids == []


def test_pushing_away_for_long_enough_breaks_away_and_resets_the_start():
    assist = autonomy()
    objects = [cube(1, 0.6, 0.0)]
    position = np.array([0.6, 0.0, 0.15])
    decisions = []
    for _ in range(60):  # up, away from the top grasp, at 0.1 m/s
        decisions.append(decide(assist, position, velocity=(0.0, 0.0, 0.1), objects=objects))
        position = position + np.array([0.0, 0.0, 0.1]) * DT * 0.2  # held back by the assistance: slow
    broken = [d.breakaway for d in decisions]
    first = broken.index(True)
    # the low-passed push (tau 0.3 s) passes 0.08 m/s after 0.3 ln 5 = 0.48 s, then the 0.5 s hold
    assert 0.96 <= first * DT <= 1.02
    assert all(broken[first:]) and all(d.alpha == 1.0 for d in decisions[first:])


def test_above_the_release_area_a_plain_open_signal_holds_the_hand_and_releases():
    area = ((0.4, -0.6, 0.1), (0.6, -0.4, 0.4))
    assist = autonomy(release_area_m=area)
    decide(assist, (0.5, 0.0, 0.2), grasp=0.5, holding=True)  # squeezing
    outside = decide(assist, (0.5, 0.0, 0.2), grasp=-0.5, holding=True)
    assert outside.hand.state == msgs.assist_status_t.HAND_SQUEEZE, "elsewhere the release is low-passed"
    moving = decide(assist, (0.5, -0.5, 0.2), velocity=(0.1, 0.0, 0.0), grasp=0.0, holding=True)
    assert moving.position_m is None and moving.hand.state == msgs.assist_status_t.HAND_SQUEEZE, \
        "over the area the user moves the held object freely"
    above = decide(assist, (0.5, -0.5, 0.2), velocity=(0.1, 0.0, 0.0), grasp=-0.5, holding=True)
    assert above.hand.state == msgs.assist_status_t.HAND_RELEASE
    np.testing.assert_allclose(above.position_m, [0.5, -0.5, 0.2]), "held where the user let go"


def turned(position, yaw_rad: float) -> np.ndarray:
    pose = hand_at(position)
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    pose[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ pose[:3, :3]
    return pose


def test_the_grasp_headed_for_is_kept_while_on_offer_though_the_wrist_turns_toward_another():
    """Near a cube's top every quarter turn of its grasp costs about nothing: choosing afresh each
    cycle flipped the wrist's target back and forth as the hand closed."""
    objects = [cube(1, 0.6, 0.0)]
    near_top = (0.6, 0.0, 0.0375 + 0.03 + 0.02)
    assist = autonomy()

    def chosen(yaw_rad: float, a: Autonomy = assist) -> str:
        return settled(a, turned(near_top, yaw_rad), objects).chosen_grasp

    first = chosen(0.0)
    assert {chosen(yaw) for yaw in np.linspace(0.0, np.pi / 2, 10)} == {first}
    assert chosen(np.pi / 2, autonomy()) != first, "afresh, the turned wrist takes another"
    decide(assist, (0.6, 0.5, 0.3), objects=objects)  # out of every envelope: the choice is let go
    assert chosen(np.pi / 2) != first


def test_a_grasp_whose_preshaped_fingers_would_meet_the_platform_is_not_offered():
    """The 2.5 cm cube's pinch spans 27 cm between F1's and F2's tips. Beside the platform, the
    quarter turns with the fingers toward it are left out, though the wrist is turned for one."""
    area = ((0.375, -0.625, 0.1), (0.625, -0.375, 0.4))  # above a 10 cm platform on a table at z 0
    small = SeenObject(3, "cube_25mm", np.array([0.5, -0.375 + 0.08, 0.0125]), UPRIGHT)
    toward_platform = next(g for g in load_object("cube_25mm").grasps if g.name == "top_90")
    pose = hand_at((0.5, small.position_m[1], 0.15))  # in the envelopes, 10 cm above the grasp pose
    pose[:3, :3] = quaternions.to_matrix(toward_platform.orientation)

    def chosen(**params) -> str:
        return settled(autonomy(**params), pose, [small]).chosen_grasp

    assert chosen() == "top_90", "with nothing to clear, the grasp the wrist is turned for"
    assert chosen(release_area_m=area) in ("top_0", "top_180")


def test_an_object_reported_turned_has_its_grasps_checked_again():
    """A tumbling cube can come to rest a quarter turn from the yaw its grasps were last checked at:
    each grasp's fingers then reach to another side, here the platform's."""
    area = ((0.375, -0.625, 0.1), (0.625, -0.375, 0.4))
    small = SeenObject(3, "cube_25mm", np.array([0.5, -0.375 + 0.08, 0.0125]), UPRIGHT)
    quarter_turn = np.array([0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)])
    pose = hand_at((0.5, small.position_m[1], 0.15))
    # top_180 of an upright cube: fingers along x, the thumb away from the platform
    pose[:3, :3] = quaternions.to_matrix([0.0, 1.0, 0.0, 0.0])

    def chosen(assist: Autonomy, obj: SeenObject) -> str:
        return settled(assist, pose, [obj]).chosen_grasp

    assist = autonomy(release_area_m=area)
    assert chosen(assist, small) == "top_180"
    # turned, its top_180 reaches toward the platform, and its top_90 is the one that top_180 was
    assert chosen(assist, replace(small, orientation_xyzw=quarter_turn)) == "top_90"
    stale = autonomy(release_area_m=area, replan_rad=10.0)
    chosen(stale, small)
    assert chosen(stale, replace(small, orientation_xyzw=quarter_turn)) == "top_180", "the check this test is for"


def test_reach_is_checked_after_the_decision_so_a_new_object_is_offered_from_the_next_cycle():
    """The IK batch would delay the command's target by about 9 ms; checked after it, a new object
    waits one cycle for its grasps, and a moved one keeps its last check until then."""
    assist = autonomy()
    pose = hand_at((0.6, 0.0, 0.0375 + 0.03 + 0.075))
    assert assist.decide(pose, NEUTRAL, np.zeros(3), 0.0, [cube(7, 0.6, 0.0)], False, True, DT).position_m is None
    assist.check_reach()
    assert cycle(assist, pose, [cube(7, 0.6, 0.0)]).chosen_grasp.startswith("top")
    far = [cube(7, 1.6, 0.0)]  # moved beyond the WAM's reach
    assert cycle(assist, hand_at((1.6, 0.0, 0.1125)), far).chosen_grasp.startswith("top"), "the last check"
    assert cycle(assist, hand_at((1.6, 0.0, 0.1125)), far).position_m is None
