"""What an operator's keys or stick mean: a 4-D command (end-effector velocity, grasp velocity).

Pure functions of the input state (no device, no clock), so that held keys and stick positions map
to the same USER_COMMAND as the decoder would send: velocity in m/s in the world frame (x toward
the table, y to the robot's left, z up), never faster than the asked speed; grasp in -1..1, > 0
closes.

Keys (their ``pygame.key.name``): W/S or Up/Down move along x, A/D or Left/Right along y, R/F or
Page Up/Page Down along z; E closes the hand, Q opens it; Shift held slows everything by
``fine_scale``. A key counts while it is held; opposite keys cancel; several directions at once
give their unit diagonal at the same speed.
"""

from collections.abc import Collection, Sequence
from dataclasses import dataclass

import numpy as np

KEY_DIRECTIONS = {
    "w": (1, 0, 0), "s": (-1, 0, 0), "a": (0, 1, 0), "d": (0, -1, 0), "r": (0, 0, 1), "f": (0, 0, -1),
    "up": (1, 0, 0), "down": (-1, 0, 0), "left": (0, 1, 0), "right": (0, -1, 0),
    "page up": (0, 0, 1), "page down": (0, 0, -1),
}
GRASP_KEYS = {"e": 1.0, "q": -1.0}
FINE_KEYS = frozenset({"left shift", "right shift"})


@dataclass(frozen=True)
class Command:
    """One 4-D command: what USER_COMMAND carries apart from its time and source."""

    velocity_m_s: tuple[float, float, float]
    grasp: float  # -1 .. 1, > 0 closes


@dataclass(frozen=True)
class GamepadLayout:
    """Which stick axes and buttons drive what; ``signs`` turn an axis's positive direction
    (SDL: right, down) into the world axis's."""

    axes: tuple[int, int, int]  # axis index for x, y, z velocity
    signs: tuple[float, float, float]
    close_button: int
    open_button: int

    @property
    def axes_needed(self) -> int:
        return max(self.axes) + 1

    @property
    def buttons_needed(self) -> int:
        return max(self.close_button, self.open_button) + 1


def command_from_keys(held: Collection[str], speed_m_s: float, grasp_speed: float,
                      fine_scale: float) -> Command:
    """The command while the keys named in ``held`` are down."""
    direction = np.sum([KEY_DIRECTIONS[key] for key in held if key in KEY_DIRECTIONS] or [(0, 0, 0)], axis=0)
    norm = np.linalg.norm(direction)
    scale = speed_m_s * (fine_scale if FINE_KEYS & set(held) else 1.0)
    velocity_m_s = direction * (scale / norm) if norm else np.zeros(3)
    grasp = sum(GRASP_KEYS[key] for key in held if key in GRASP_KEYS)
    return Command(_floats(velocity_m_s), grasp_speed * grasp)


def command_from_gamepad(axes: Sequence[float], buttons: Sequence[bool], layout: GamepadLayout,
                         deadzone: float, speed_m_s: float, grasp_speed: float) -> Command:
    """The command for stick ``axes`` (-1..1 each) and ``buttons``: full deflection of one axis is
    ``speed_m_s``, and a diagonal is capped at it."""
    deflection = np.array([sign * deadband(axes[index], deadzone)
                           for index, sign in zip(layout.axes, layout.signs)])
    velocity_m_s = speed_m_s * deflection
    speed = np.linalg.norm(velocity_m_s)
    if speed > speed_m_s:
        velocity_m_s *= speed_m_s / speed
    grasp = float(bool(buttons[layout.close_button])) - float(bool(buttons[layout.open_button]))
    return Command(_floats(velocity_m_s), grasp_speed * grasp)


def deadband(value: float, deadzone: float) -> float:
    """An axis reading with the resting noise below ``deadzone`` removed, rescaled so that the
    output still rises continuously from 0 to 1 at full deflection."""
    magnitude = min(abs(value), 1.0)
    if magnitude <= deadzone:
        return 0.0
    return float(np.copysign((magnitude - deadzone) / (1.0 - deadzone), value))


def _floats(vector) -> tuple[float, float, float]:
    return tuple(float(v) + 0.0 for v in vector)  # + 0.0: no -0.0 in the messages
