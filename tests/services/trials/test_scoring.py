"""The scorer on hand-built sequences of the scene's truth: what counts as a grasp, a lift, a drop,
a release, a success, a transfer, a wrong block, and when the time is up."""

import numpy as np
import pytest

from ait import msgs
from ait.trial_summary import summarize
from services.trials.scoring import Region, Rules, Scorer, Seen

E = msgs.trial_event_t
DT = 0.02  # SIM_TRUTH's 50 Hz
CUBE_HALF_M = 0.025
START = np.array([0.5, 0.1, CUBE_HALF_M])
PLATFORM = Region((0.375, -0.625), (0.625, -0.375), top_z_m=0.1)
ON_PLATFORM = np.array([0.5, -0.5, 0.1 + CUBE_HALF_M])
STILL = np.zeros(3)


def rules(**overrides) -> Rules:
    values = dict(goal="place", target="cube", rest_height_m=CUBE_HALF_M, time_limit_s=120.0, destination=PLATFORM)
    return Rules(**{**values, **overrides})


def on_table(position=START) -> Seen:
    return Seen(np.asarray(position, float), STILL, touching_hand=False, touching_table=True)


def in_hand(position) -> Seen:
    return Seen(np.asarray(position, float), np.array([0.0, 0.0, 0.05]), touching_hand=True, touching_table=False)


def falling(position) -> Seen:
    return Seen(np.asarray(position, float), np.array([0.0, 0.0, -0.5]), touching_hand=False, touching_table=False)


class Run:
    """Feeds the scorer one snapshot per 20 ms and keeps (kind, t, detail) of what it says."""

    def __init__(self, scorer_rules: Rules):
        self.scorer = Scorer(scorer_rules)
        self.t = 0.0
        self.events: list[tuple[int, float, str]] = []

    def hold(self, seconds: float, seen, fingers: int = 3, name: str = "cube", **others: Seen) -> "Run":
        """``seen``: a Seen, or a function of the time in this stretch giving one."""
        for i in range(round(seconds / DT)):
            snapshot = seen(i * DT) if callable(seen) else seen
            for event in self.scorer.update(self.t, {name: snapshot, **others}, fingers):
                self.events.append((event.kind, round(self.t, 2), event.detail))
            self.t += DT
        return self

    def kinds(self) -> list[int]:
        return [kind for kind, _, _ in self.events]


def carried(start, end, seconds):
    return lambda t: in_hand(np.asarray(start) + (np.asarray(end) - start) * min(1.0, t / seconds))


def test_an_arat_object_carried_and_set_on_the_platform_is_a_success():
    up = START + [0.0, 0.0, 0.15]
    run = (Run(rules()).hold(2.0, on_table()).hold(1.0, carried(START, up, 1.0))
           .hold(2.0, carried(up, ON_PLATFORM + [0, 0, 0.05], 2.0)).hold(0.2, falling(ON_PLATFORM + [0, 0, 0.02]))
           .hold(1.0, Seen(ON_PLATFORM, STILL, False, False)))
    assert run.kinds() == [E.EVENT_GRASP, E.EVENT_LIFT, E.EVENT_RELEASE, E.EVENT_SUCCESS]
    grasp_s, lift_s = run.events[0][1], run.events[1][1]
    assert 2.5 <= grasp_s <= 2.55, "a grasp counts once the hold lasted grasp_s"
    assert grasp_s <= lift_s < 3.0, "lifted: its bottom 5 cm above the table"
    summary = summarize(run.events)
    assert summary.outcome == E.EVENT_SUCCESS and summary.first_grasp_s == grasp_s and summary.drops == 0
    assert 5.5 < summary.completion_s < 5.6, "at rest on the platform for rest_s after the release"


def test_an_object_carried_up_in_closed_fingers_that_press_no_pad_is_held_but_not_one_touched_on_the_platform():
    """A small cube inside fully closed fingers rests on them and presses no pad: carried up off the
    table it is held all the same; a hand that touches it as it stands on the platform is not a grasp."""
    up = START + [0.0, 0.0, 0.15]
    run = (Run(rules()).hold(0.5, carried(START, START + [0, 0, 0.01], 0.5), fingers=0)
           .hold(1.0, carried(START + [0, 0, 0.01], up, 0.5), fingers=0))
    assert run.kinds() == [E.EVENT_GRASP, E.EVENT_LIFT]
    assert run.events[0][1] > 0.5 + 0.5, "not while it was still low, in the hand but pressed by no pad"
    run = Run(rules()).hold(2.0, Seen(ON_PLATFORM, STILL, touching_hand=True, touching_table=False), fingers=0)
    assert run.kinds() == []


def test_pushing_the_object_over_the_table_or_a_flicker_of_contact_is_no_grasp():
    pushed = Seen(START, np.array([0.1, 0.0, 0.0]), touching_hand=True, touching_table=True)
    run = Run(rules()).hold(1.0, pushed).hold(DT * 3, in_hand(START + [0, 0, 0.01])).hold(1.0, on_table())
    assert run.kinds() == []
    run.hold(1.0, in_hand(START + [0, 0, 0.01]), fingers=1)
    assert run.kinds() == [], "touching the hand with one finger pressing: not held"


def test_an_object_flicked_up_and_out_of_the_hand_at_once_was_never_grasped_nor_dropped():
    up = START + [0.0, 0.0, 0.03]
    run = Run(rules()).hold(0.4, carried(START, up, 0.2)).hold(0.1, falling(up)).hold(1.0, on_table())
    assert run.kinds() == []
    run.hold(0.6, carried(START, up, 0.2)).hold(0.2, falling(up))
    assert run.kinds() == [E.EVENT_GRASP, E.EVENT_DROP], "held for grasp_s: a grasp, and then a drop"


def test_a_drop_then_a_quick_regrasp_counts_one_drop_and_two_grasps():
    up = START + [0.0, 0.0, 0.1]
    run = (Run(rules()).hold(1.0, carried(START, up, 0.5)).hold(0.2, falling(up - [0, 0, 0.05]))
           .hold(1.0, on_table(START + [0.05, 0, 0])).hold(1.0, carried(START + [0.05, 0, 0], up, 0.5)))
    assert run.kinds() == [E.EVENT_GRASP, E.EVENT_LIFT, E.EVENT_DROP, E.EVENT_GRASP, E.EVENT_LIFT]
    summary = summarize(run.events)
    assert summary.drops == 1 and summary.outcome == -1 and summary.first_grasp_s == run.events[0][1]


def test_a_release_that_falls_off_the_platform_is_a_drop_and_out_of_reach_a_failure():
    over = ON_PLATFORM + [0.1, 0.0, 0.05]  # over its edge
    run = (Run(rules()).hold(1.0, carried(START, over, 0.5)).hold(0.2, falling(over))
           .hold(0.2, on_table([0.64, -0.5, CUBE_HALF_M])))
    assert run.kinds() == [E.EVENT_GRASP, E.EVENT_LIFT, E.EVENT_RELEASE, E.EVENT_DROP]
    assert run.events[-1][2] == "fell off the destination"
    run.hold(1.0, on_table([0.64, -0.9, -0.3]))  # rolled off the table
    assert run.kinds()[-1] == E.EVENT_FAILURE and run.events[-1][2] == "out of reach"
    assert run.scorer.ended and run.scorer.update(run.t, {"cube": on_table()}, 3) == []


def test_the_time_limit_ends_a_trial_with_a_timeout_at_the_limit():
    run = Run(rules(time_limit_s=3.0)).hold(5.0, on_table())
    assert run.events == [(E.EVENT_TIMEOUT, 3.0, "")]
    assert summarize(run.events).outcome == E.EVENT_TIMEOUT


PARTITION = Region(top_z_m=0.152, far_y_m=-0.205)
BLOCK_HALF_M = 0.0375


def test_box_and_blocks_counts_a_block_carried_over_the_partition_and_wants_it_put_back():
    bnb = rules(goal="transfer", target="block", rest_height_m=BLOCK_HALF_M, destination=PARTITION,
                time_limit_s=20.0)
    near, high = np.array([0.5, 0.0, BLOCK_HALF_M]), np.array([0.5, -0.1, 0.25])
    beyond = np.array([0.5, -0.35, 0.25])
    run = (Run(bnb).hold(1.0, carried(near, high, 0.8), name="block")
           .hold(1.0, carried(high, beyond, 0.8), name="block")
           .hold(0.3, falling(beyond - [0, 0, 0.1]), name="block")
           .hold(0.2, on_table(beyond * [1, 1, 0] + [0, 0, BLOCK_HALF_M]), name="block"))
    assert run.kinds() == [E.EVENT_GRASP, E.EVENT_LIFT, E.EVENT_RELEASE, E.EVENT_TRANSFER]
    assert run.scorer.wants_reset and run.scorer.transfers == 1
    run.scorer.placed()
    low_beyond = np.array([0.5, -0.3, 0.06])  # round the partition's end, below its top: no transfer
    run.hold(1.0, carried(near, low_beyond, 0.8), name="block")
    run.hold(0.2, on_table(low_beyond * [1, 1, 0]), name="block")
    assert run.kinds()[-1] == E.EVENT_DROP and run.scorer.transfers == 1 and run.scorer.wants_reset
    run.scorer.placed()
    run.hold(20.0, on_table(near), name="block")
    kind, t, detail = run.events[-1]
    assert (kind, detail) == (E.EVENT_TIMEOUT, "1 transfers") and t == pytest.approx(20.0, abs=DT)
    assert summarize(run.events).transfers == 1


def test_multi_object_lifting_the_named_block_succeeds_and_grasping_the_other_fails():
    multi = rules(goal="lift", target="block_yellow", rest_height_m=BLOCK_HALF_M, destination=Region(),
                  others=("block_wood",))
    yellow, wood = np.array([0.5, 0.1, BLOCK_HALF_M]), np.array([0.5, -0.1, BLOCK_HALF_M])
    right = Run(multi).hold(1.0, carried(yellow, yellow + [0, 0, 0.1], 0.5), name="block_yellow",
                            block_wood=on_table(wood))
    assert right.kinds() == [E.EVENT_GRASP, E.EVENT_LIFT, E.EVENT_SUCCESS]
    wrong = Run(multi).hold(1.0, on_table(yellow), name="block_yellow", block_wood=in_hand(wood + [0, 0, 0.02]))
    assert wrong.kinds() == [E.EVENT_FAILURE] and wrong.events[0][2] == "grasped block_wood, not block_yellow"


@pytest.mark.parametrize("kind", [E.EVENT_SUCCESS, E.EVENT_FAILURE])
def test_a_declared_terminal_event_ends_the_trial(kind):
    scorer = Scorer(rules())
    assert [e.kind for e in scorer.declared(E.EVENT_GRASP, "")] == [E.EVENT_GRASP]
    assert [(e.kind, e.detail) for e in scorer.declared(kind, "note")] == [(kind, "note")]
    assert scorer.ended and scorer.declared(E.EVENT_DROP, "") == [] and scorer.expire(1e9) == []
