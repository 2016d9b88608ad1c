"""Hand assistance in AIT (the paper's "Experimental Setup"): preshape on entering the envelope,
the user's close held back until the hand is near the grasp pose, a squeeze while holding, and a
release only on a deliberate open signal.

The release signal is low-pass filtered, the paper's session-2 change: a decoder's brief swings
toward "open" in transport no longer drop the object.
"""

import math
from dataclasses import dataclass

from ait import msgs
from ait.model_library.objects import Grasp
from ait.runtime.params import param

Status, Target = msgs.assist_status_t, msgs.servo_target_t


@dataclass(frozen=True)
class HandAssistParams:
    close_threshold: float = param(0.2, "a grasp velocity above this is a close signal")
    close_distance_m: float = param(0.02, "the user's close is let through once the hand is this close to the grasp "
                                          "(or within the grasp's own tolerance, if less)")
    release_threshold: float = param(0.4, "the low-passed open signal (-grasp velocity) that releases a held object")
    release_time_constant_s: float = param(0.3, "time constant of the release signal's low-pass")
    default_squeeze: float = param(0.5, "squeeze of an object closed on outside any envelope")
    pinch_hold_rad: float = param(0.05, "a pinch holds F1 and F2 this far past their mean angle at the grip")
    contact_n: float = param(1.0, "a finger touches the object when its pad presses this hard")
    grip_fingers: int = param(2, "the hand holds an object when this many fingers touch it")
    stall_rad_s: float = param(0.3, "rad/s, a touching finger grips once its inner link closes slower than this")
    open_rad: float = param(0.3, "after a release the hand is open when every inner link is below this")


ALL_FINGERS_MOVE = (False, False, False)


@dataclass(frozen=True)
class HandAction:
    state: int  # ASSIST_STATUS HAND_*
    mode: int  # SERVO_TARGET HAND_*
    velocity: float = 0.0  # -1 .. 1 (HAND_VELOCITY)
    preset: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # F1, F2, F3, spread (HAND_PRESET)
    squeeze: float = 0.0  # HAND_SQUEEZE
    still: tuple[bool, bool, bool] = ALL_FINGERS_MOVE  # F1, F2, F3 left where they are (VELOCITY, SQUEEZE)


def preset_of(grasp: Grasp) -> tuple[float, float, float, float]:
    shape = grasp.preshape
    return shape.f1_rad, shape.f2_rad, shape.f3_rad, shape.spread_rad


class HandAssist:
    """The hand's part of the assistance: ``update`` once per command."""

    def __init__(self, params: HandAssistParams = HandAssistParams()):
        self.params = params
        self.state = Status.HAND_USER
        self.open_signal = 0.0  # low-passed max(-grasp velocity, 0)
        self.squeeze = params.default_squeeze
        # the last preshape's fingers that closing leaves still: a pinch's thumb stays out of the way
        # while F1 and F2 face each other, also when the user breaks away and closes on their own
        self.still = ALL_FINGERS_MOVE
        self.pinch: tuple[float, float, float, float] | None = None  # the last preshape, if a pinch's
        self.pinch_hold: tuple[float, float, float, float] | None = None  # F1, F2, F3, spread held while squeezing
        self.just_released = False  # the hand opened after a release in the last update
        self.let_through = False  # the user's close went through at this envelope's grasp pose

    def update(self, grasp_velocity: float, grasp: Grasp | None, distance_m: float, holding: bool,
               hand_open: bool, dt: float, quick_release: bool = False,
               inner_rad: tuple[float, float, float] | None = None) -> HandAction:
        """``grasp``: the chosen grasp while the hand is in its envelope under assistance, else None;
        ``distance_m``: from the hand to its grasp pose; ``holding``: fingers press on something;
        ``quick_release``: above a release area, where any open signal lets go; ``inner_rad``: the
        fingers' inner links (None: not measured). Returns what the hand should do.

        A pinch is squeezed by position: F1 and F2 to a little past their mean angle at the grip.
        Pressed with equal torques, backdrivable fingers leave the cube free to drift along the
        pinch, the one closing as the other gives, until it squirts out (the emulated fingers are
        backdrivable; the real ones are not). Held to one angle, each finger pushes the cube back
        once it has gone the hold's margin past it."""
        p = self.params
        decay = math.exp(-dt / p.release_time_constant_s)
        self.open_signal = decay * self.open_signal + (1.0 - decay) * max(-grasp_velocity, 0.0)
        self.just_released = False
        opening = self.open_signal > p.release_threshold or quick_release and grasp_velocity < -p.close_threshold
        if self.state == Status.HAND_SQUEEZE and holding and opening:
            self.state = Status.HAND_RELEASE
        if self.state == Status.HAND_RELEASE:
            if not hand_open:
                return HandAction(self.state, Target.HAND_VELOCITY, velocity=-1.0)
            self.state, self.open_signal, self.just_released = Status.HAND_USER, 0.0, True
        elif holding and (self.state == Status.HAND_SQUEEZE or grasp_velocity >= 0.0):
            # closed on an object: hold it through the decoder's swings until a deliberate release
            if self.state != Status.HAND_SQUEEZE:  # the grip is taken
                self.pinch_hold = None
                if self.pinch is not None and inner_rad is not None:
                    held = (inner_rad[0] + inner_rad[1]) / 2.0 + p.pinch_hold_rad
                    self.pinch_hold = (held, held, *self.pinch[2:])
            self.state = Status.HAND_SQUEEZE
            if self.pinch_hold is not None:
                return HandAction(self.state, Target.HAND_PRESET, preset=self.pinch_hold)
            return HandAction(self.state, Target.HAND_SQUEEZE, squeeze=self.squeeze, still=self.still)
        closing = grasp_velocity > p.close_threshold
        # once the close has gone through, the hand is the user's until it leaves the envelope or
        # the user deliberately opens: a pause in closing is no call to open the fingers back to
        # the preshape (they let go of a ball they had just caged)
        self.let_through = grasp is not None and not opening and not self.just_released and (
            self.let_through or (closing and distance_m <= min(p.close_distance_m, grasp.tolerance_m)))
        if grasp is None or self.let_through:
            self.state = Status.HAND_USER
            return HandAction(self.state, Target.HAND_VELOCITY, velocity=grasp_velocity, still=self.still)
        self.squeeze, self.still = grasp.squeeze, grasp.still_fingers
        self.pinch = preset_of(grasp) if grasp.pinch else None
        self.state = Status.HAND_CLOSE_SUPPRESSED if closing else Status.HAND_PRESHAPE
        return HandAction(self.state, Target.HAND_PRESET, preset=preset_of(grasp))
