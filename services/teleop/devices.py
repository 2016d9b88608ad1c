"""The operator's keyboard and gamepad, read through SDL (pygame): the thin layer between the
hardware and :mod:`mapping`.

Each device is polled once per teleop tick and returns its state (held keys; axes and buttons), or
None while it cannot be read. The keyboard is read from a small window, as SDL only gives key
releases to a focused window; losing focus lets every key go, so that a held key never outlives
the operator's attention. The gamepad needs no window (SDL's dummy video driver) and is read even
while another window has focus.
"""

import os

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402 - after the variable that keeps its greeting off the service's log

from ait.runtime import ParamError  # noqa: E402

KEYBOARD_WINDOW_PX = (480, 60)


class DeviceUnavailable(ParamError):
    """The device the parameters name is not there; the message says what was found and what to do."""


class Keyboard:
    """Held keys, by ``pygame.key.name``, from the events of a focused window."""

    def __init__(self, caption: str):
        try:
            pygame.display.init()
            pygame.display.set_mode(KEYBOARD_WINDOW_PX)
        except pygame.error as error:
            raise DeviceUnavailable(
                f"teleop: the keyboard is read from a window, and SDL cannot open one: {error}; run it "
                f"on a desktop session (DISPLAY or WAYLAND_DISPLAY set), or use device=gamepad") from None
        pygame.display.set_caption(caption)
        self.held: set[str] = set()

    def read(self) -> frozenset[str]:
        for event in pygame.event.get():
            if event.type == pygame.KEYDOWN:
                self.held.add(pygame.key.name(event.key))
            elif event.type == pygame.KEYUP:
                self.held.discard(pygame.key.name(event.key))
            elif event.type in (pygame.WINDOWFOCUSLOST, pygame.QUIT):
                self.held.clear()
        return frozenset(self.held)

    def close(self) -> None:
        pygame.display.quit()


class Gamepad:
    """Axes (-1..1) and buttons of SDL joystick ``index``; None from unplugging to replugging."""

    def __init__(self, index: int, axes_needed: int, buttons_needed: int):
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        os.environ.setdefault("SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", "1")
        pygame.display.init()  # SDL's event pump, which updates the joysticks, needs video up
        pygame.joystick.init()
        self.index, self.axes_needed, self.buttons_needed = index, axes_needed, buttons_needed
        self.joystick = self._open()

    def _open(self) -> pygame.joystick.JoystickType:
        count = pygame.joystick.get_count()
        if self.index >= count:
            raise DeviceUnavailable(
                f"teleop: no gamepad at joystick index {self.index}: SDL sees {count} joystick(s); plug "
                f"one in (and check that /dev/input/event* is readable), or use device=keyboard")
        joystick = pygame.joystick.Joystick(self.index)
        if joystick.get_numaxes() < self.axes_needed or joystick.get_numbuttons() < self.buttons_needed:
            raise DeviceUnavailable(
                f"teleop: gamepad {joystick.get_name()!r} has {joystick.get_numaxes()} axes and "
                f"{joystick.get_numbuttons()} buttons; the layout needs {self.axes_needed} and "
                f"{self.buttons_needed} (set gamepad_axes, close_button, open_button)")
        return joystick

    @property
    def name(self) -> str:
        return self.joystick.get_name() if self.joystick else ""

    def read(self) -> tuple[tuple[float, ...], tuple[bool, ...]] | None:
        for event in pygame.event.get():
            if (event.type == pygame.JOYDEVICEREMOVED and self.joystick
                    and event.instance_id == self.joystick.get_instance_id()):
                self.joystick = None
            elif event.type == pygame.JOYDEVICEADDED and self.joystick is None:
                try:
                    self.joystick = self._open()
                except DeviceUnavailable:
                    pass  # another device, or not ours: keep waiting for ours
        if self.joystick is None:
            return None
        return (tuple(self.joystick.get_axis(i) for i in range(self.joystick.get_numaxes())),
                tuple(bool(self.joystick.get_button(i)) for i in range(self.joystick.get_numbuttons())))

    def close(self) -> None:
        if self.joystick:
            self.joystick.quit()
        pygame.display.quit()
