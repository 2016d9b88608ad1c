import numpy as np
import pytest

from services.subject.phases import (
    Action,
    Phase,
    Plan,
    Seen,
    SeenObject,
    State,
    Task,
    first_state,
    goal_of,
    hand_aperture,
    next_state,
)
from services.subject.sight import Stillness

PLAN = Plan(rest_m=(0.5, 0.0, 0.4))
CUBE_M = np.array([0.5, 0.1, 0.04])
DESTINATION_M = np.array([0.5, -0.5, 0.1])
LIFT = Task(Action.GRASP_LIFT, "cube", lift_height_m=0.1)
CARRY = Task(Action.TRANSPORT, "cube", destination_m=DESTINATION_M)


def seen(hand_m, aperture=0.0, cube_m=CUBE_M, touching=False) -> Seen:
    return Seen(np.asarray(hand_m, float), aperture, {"cube": SeenObject(np.asarray(cube_m, float), touching)})


def after(state: State, task: Task, view: Seen) -> Phase:
    return next_state(state, task, view, PLAN).phase


@pytest.mark.parametrize("action, phase", [
    (Action.REST, Phase.REST), (Action.WATCH, Phase.WATCH), (Action.REACH, Phase.REACH),
    (Action.GRASP_LIFT, Phase.REACH), (Action.TRANSPORT, Phase.REACH), (Action.RETURN, Phase.RETURN)])
def test_each_instruction_starts_in_its_phase(action, phase):
    assert first_state(Task(action)).phase == phase


def test_the_action_values_are_the_messages():
    from ait import msgs
    assert {a.name: a.value for a in Action} == {name[7:]: getattr(msgs.task_t, name)
                                                 for name in dir(msgs.task_t) if name.startswith("ACTION_")}


def test_the_hand_closes_only_once_at_the_object_with_the_hand_open_or_preshaped():
    reach = State(Phase.REACH)
    assert after(reach, LIFT, seen(CUBE_M + [0.0, 0.04, 0.0])) == Phase.REACH, "4 cm away"
    assert after(reach, LIFT, seen(CUBE_M + [0.0, 0.02, 0.0], aperture=0.5)) == Phase.REACH, "hand half closed"
    assert after(reach, LIFT, seen(CUBE_M + [0.0, 0.02, 0.0])) == Phase.GRASP
    assert after(reach, LIFT, seen(CUBE_M + [0.0, 0.02, 0.0], aperture=0.2)) == Phase.GRASP, "preshaped"


def test_a_grasp_holds_once_the_fingers_are_round_the_object_and_lifts_from_there():
    grasp, hand = State(Phase.GRASP), CUBE_M + [0.01, 0.0, 0.0]
    assert after(grasp, LIFT, seen(hand, aperture=0.5)) == Phase.GRASP, "closed past 0.3 but not touching"
    assert after(grasp, LIFT, seen(hand, aperture=0.2, touching=True)) == Phase.GRASP, "touching, not closed"
    lifted = next_state(grasp, LIFT, seen(hand, aperture=0.4, touching=True), PLAN)
    assert lifted.phase == Phase.LIFT and lifted.lift_from_m == pytest.approx(hand)
    assert goal_of(lifted, LIFT, seen(hand), PLAN).position_m == pytest.approx(hand + [0, 0, 0.1])


def test_a_grasp_pushed_off_the_object_or_closed_on_nothing_is_tried_again():
    grasp = State(Phase.GRASP)
    assert after(grasp, LIFT, seen(CUBE_M + [0.07, 0.0, 0.0], aperture=0.2)) == Phase.REACH, "7 cm off"
    assert after(grasp, LIFT, seen(CUBE_M + [0.05, 0.0, 0.0], aperture=0.2)) == Phase.GRASP, "5 cm: keep at it"
    assert after(grasp, LIFT, seen(CUBE_M, aperture=0.95)) == Phase.REACH, "closed on nothing"


def test_grasp_lift_holds_the_object_up_and_reaches_again_after_a_drop():
    hand = CUBE_M.copy()
    lift = State(Phase.LIFT, lift_from_m=hand)
    up = hand + [0, 0, 0.08]
    short = hand + [0, 0, 0.06]
    assert after(lift, LIFT, seen(short, 0.4, cube_m=short, touching=True)) == Phase.LIFT, "4 cm short"
    hold = next_state(lift, LIFT, seen(hand + [0, 0, 0.075], 0.4, cube_m=up, touching=True), PLAN)
    assert hold.phase == Phase.HOLD
    assert goal_of(hold, LIFT, seen(up), PLAN).position_m == pytest.approx(hand + [0, 0, 0.1])
    assert after(hold, LIFT, seen(up, 0.4, cube_m=up + [0, 0, -0.07], touching=False)) == Phase.HOLD, \
        "7 cm below the hand: slipping, not yet fallen"
    assert after(hold, LIFT, seen(hand + [0, 0, 0.1], 0.4, cube_m=CUBE_M, touching=False)) == Phase.REACH, \
        "10 cm below, on the table again"


def test_transport_lifts_straight_up_carries_level_releases_and_returns():
    in_hand = np.array([0.0, 0.0, 0.03])  # the cube hangs 3 cm below the hand
    hand = CUBE_M + in_hand
    lift = State(Phase.LIFT, lift_from_m=hand)
    # up until the cube is clear above its destination: 0.1 + 0.03 + 0.05 for the hand
    up = np.array([hand[0], hand[1], DESTINATION_M[2] + in_hand[2] + PLAN.carry_clearance_m])
    goal = goal_of(lift, CARRY, seen(hand, 0.4, cube_m=CUBE_M, touching=True), PLAN)
    assert goal.position_m == pytest.approx(up), "straight up to the carry height"
    halfway = next_state(lift, CARRY, seen(hand + [0, 0, 0.05], 0.4, cube_m=CUBE_M + [0, 0, 0.05], touching=True),
                         PLAN)
    assert halfway.phase == Phase.LIFT, "5 cm up is not yet clear of the platform"
    carry = next_state(lift, CARRY, seen(up, 0.4, cube_m=up - in_hand, touching=True), PLAN)
    assert carry.phase == Phase.TRANSPORT
    over_m = DESTINATION_M + in_hand + [0, 0, PLAN.carry_clearance_m]
    goal = goal_of(carry, CARRY, seen(up, 0.4, cube_m=up - in_hand, touching=True), PLAN)
    assert goal.position_m == pytest.approx(over_m), "carries it level, over the destination"
    assert goal.aperture == pytest.approx(0.4 + PLAN.holding_squeeze), "a light squeeze while carrying"
    low = State(Phase.LIFT, lift_from_m=np.array([0.5, 0.1, 0.3]))  # already above the carry height
    assert goal_of(low, CARRY, seen(low.lift_from_m, 0.4, cube_m=low.lift_from_m - in_hand), PLAN).position_m == \
        pytest.approx(low.lift_from_m + [0, 0, PLAN.carry_clearance_m]), "lifted by the clearance at least"
    release = next_state(carry, CARRY, seen(over_m + [0.02, 0, 0], 0.4, cube_m=over_m, touching=True), PLAN)
    assert release.phase == Phase.RELEASE
    goal = goal_of(release, CARRY, seen(over_m), PLAN)
    assert goal.position_m is None and goal.aperture == 0.0
    assert after(release, CARRY, seen(over_m, 0.2, cube_m=over_m, touching=True)) == Phase.RELEASE
    back = next_state(release, CARRY, seen(over_m, 0.1, cube_m=DESTINATION_M), PLAN)
    assert back.phase == Phase.RETURN
    assert goal_of(back, CARRY, seen(over_m), PLAN).position_m == pytest.approx(PLAN.rest_m)


def test_reach_and_return_go_to_their_points_and_stay_there():
    reach = Task(Action.REACH, destination_m=DESTINATION_M)
    state = first_state(reach)
    at = seen(DESTINATION_M)
    assert next_state(state, reach, at, PLAN) == state
    assert goal_of(state, reach, at, PLAN).position_m == pytest.approx(DESTINATION_M)
    for action in (Action.REST, Action.WATCH):
        goal = goal_of(first_state(Task(action)), Task(action), at, PLAN)
        assert goal.position_m is None and goal.aperture is None, "no intention of its own"


def test_an_object_out_of_view_is_waited_for():
    state, view = State(Phase.REACH), Seen(np.array([0.4, 0.0, 0.3]), 0.0, {})
    assert next_state(state, LIFT, view, PLAN) == state
    assert goal_of(state, LIFT, view, PLAN).position_m == pytest.approx(view.hand_m)


def test_the_hand_goes_for_where_the_fingers_hold_the_object_not_its_centre():
    cube = SeenObject(CUBE_M, False, aim_height_m=0.03)
    view = Seen(CUBE_M + [0.0, 0.0, 0.03], 0.0, {"cube": cube})
    assert goal_of(State(Phase.REACH), LIFT, view, PLAN).position_m == pytest.approx(CUBE_M + [0, 0, 0.03])
    assert after(State(Phase.REACH), LIFT, view) == Phase.GRASP, "at the aim point: close"


def test_the_hand_looks_as_closed_as_its_two_most_closed_fingers():
    assert hand_aperture([1.0, 1.0, 1.0], 2.0) == 0.5
    assert hand_aperture([2.0, 1.6, 0.0], 2.0) == pytest.approx(0.9), "a pinch: F1 and F2 closed, the thumb open"
    assert hand_aperture([0.2, 0.6, 0.4], 2.0) == pytest.approx(0.25)


def test_a_hand_that_stays_put_near_the_object_is_as_near_as_it_gets():
    """Held at a pinch's grasp pose 4 cm above the aim, the hand is closed once it has stayed put."""
    hand_m = CUBE_M + [0.0, 0.0, 0.04]
    assert after(State(Phase.REACH), LIFT, seen(hand_m)) == Phase.REACH
    stayed = Seen(hand_m, 0.0, {"cube": SeenObject(CUBE_M, False)}, still_s=PLAN.stayed_s)
    assert after(State(Phase.REACH), LIFT, stayed) == Phase.GRASP
    far = Seen(CUBE_M + [0.0, 0.0, 0.07], 0.0, {"cube": SeenObject(CUBE_M, False)}, still_s=5.0)
    assert after(State(Phase.REACH), LIFT, far) == Phase.REACH, "stopped farther than off_object_m: not there"


def test_stillness_counts_from_where_the_hand_came_to_rest():
    still = Stillness(radius_m=0.01)
    assert still.update(np.zeros(3), 1.0) == 0.0
    assert still.update(np.array([0.008, 0.0, 0.0]), 1.5) == 0.5
    assert still.update(np.array([-0.009, 0.0, 0.0]), 2.0) == 1.0, "within the radius of the rest point"
    assert still.update(np.array([0.0, 0.02, 0.0]), 2.5) == 0.0, "moved on: a new rest point"
    assert still.update(np.array([0.0, 0.025, 0.0]), 3.0) == 0.5
