"""What HAND_STATE says about a grasp, for every reader of it (the servo's payload, the assistance)."""

from ait import msgs


def fingers_touching(hand: msgs.hand_state_t, contact_n: float) -> int:
    """The fingers whose pad presses with at least ``contact_n``. Not the breakaway flags: a clutch stays
    broken away while its motor closes, also once the object has slipped out of the hand."""
    return sum(force >= contact_n for force in hand.pad_force[1:])
