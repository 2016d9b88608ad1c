"""The BarrettHand command from the target's hand mode."""

from dataclasses import dataclass

from ait import msgs

Target = msgs.servo_target_t
IDLE, VELOCITY, POSITION = (msgs.hand_command_t.MODE_IDLE, msgs.hand_command_t.MODE_VELOCITY,
                            msgs.hand_command_t.MODE_POSITION)
FULL_EFFORT = 1.0


@dataclass(frozen=True)
class HandMotors:
    """Per motor (F1, F2, F3, spread): mode, value (rad/s or rad) and effort fraction."""

    modes: tuple[int, int, int, int]
    values: tuple[float, float, float, float]
    efforts: tuple[float, float, float, float]


def hand_motors(target: Target | None, finger_speed_rad_s: float) -> HandMotors:
    """KEEP (or no target): every motor holds; VELOCITY: the fingers at hand_velocity x full speed;
    PRESET: every motor to its preset; SQUEEZE: the fingers close at full speed with the effort
    ``squeeze``, which is what they keep pressing with once they touch. In VELOCITY and SQUEEZE,
    the fingers marked still hold where they are, and the spread always does."""
    mode = Target.HAND_KEEP if target is None else target.hand_mode
    if mode == Target.HAND_PRESET:
        return HandMotors((POSITION,) * 4, tuple(target.hand_preset), (FULL_EFFORT,) * 4)
    if mode == Target.HAND_KEEP:
        return HandMotors((IDLE,) * 4, (0.0,) * 4, (FULL_EFFORT,) * 4)
    speed, effort = ((target.hand_velocity * finger_speed_rad_s, FULL_EFFORT) if mode == Target.HAND_VELOCITY
                     else (finger_speed_rad_s, target.squeeze))
    still = tuple(target.hand_finger_still)
    return HandMotors((*(IDLE if s else VELOCITY for s in still), IDLE),
                      (*(0.0 if s else speed for s in still), 0.0),
                      (*(FULL_EFFORT if s else effort for s in still), FULL_EFFORT))
