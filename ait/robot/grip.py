"""What HAND_STATE says about a grasp, for every reader of it (the servo's payload, the assistance)."""

from ait import msgs


def fingers_touching(hand: msgs.hand_state_t, contact_n: float) -> int:
    """The fingers whose pad presses with at least ``contact_n``. Not the breakaway flags: a clutch stays
    broken away while its motor closes, also once the object has slipped out of the hand."""
    return sum(force >= contact_n for force in hand.pad_force[1:])


def fingers_gripping(hand: msgs.hand_state_t, before: msgs.hand_state_t | None, contact_n: float,
                     stall_rad_s: float) -> int:
    """The fingers that press with at least ``contact_n`` and have stopped closing (inner link slower
    than ``stall_rad_s`` since ``before``, an earlier reading): a pinch's fingertips sweep along the
    table under a small object, pressing their pads on it, and that is no grip yet."""
    dt = 0.0 if before is None else (hand.utime - before.utime) / 1e6
    rates = [(now - then) / dt for now, then in zip(hand.inner, before.inner)] if dt > 0.0 else [0.0] * 3
    return sum(force >= contact_n and rate <= stall_rad_s for force, rate in zip(hand.pad_force[1:], rates))


def holds(hand: msgs.hand_state_t, before: msgs.hand_state_t | None, held: bool, contact_n: float,
          stall_rad_s: float, grip_fingers: int) -> bool:
    """Whether the hand holds an object, ``held``: it held one until now. A grip begins once
    ``grip_fingers`` pressing fingers have stopped closing, and lasts while they press: a held object
    slipping in the fingers lets them close a little further, and is still held."""
    if held:
        return fingers_touching(hand, contact_n) >= grip_fingers
    return fingers_gripping(hand, before, contact_n, stall_rad_s) >= grip_fingers
