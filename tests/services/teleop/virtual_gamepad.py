"""A gamepad that SDL itself presents as a joystick (SDL_JoystickAttachVirtual, SDL >= 2.0.14),
so that tests drive the teleop service through the same pygame calls as a plugged-in pad.

pygame does not wrap SDL's virtual joysticks; they are reached with ctypes in the SDL library that
pygame's wheel ships and has already loaded.
"""

import ctypes
import os
from pathlib import Path

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402

# a plain joystick: as a game controller SDL would start axes 4 and 5 (its triggers) fully pressed
SDL_JOYSTICK_TYPE_UNKNOWN = 0
AXIS_SCALE, AXIS_MAX = 32768, 32767  # pygame reads an axis as raw / 32768: -1.0 .. 0.99997


def _sdl() -> ctypes.CDLL:
    libs = Path(pygame.__file__).parent.with_name("pygame.libs")
    found = sorted(libs.glob("libSDL2-2*.so*"))
    assert found, f"no SDL library in {libs}: the tests expect pygame's manylinux wheel"
    sdl = ctypes.CDLL(str(found[0]))
    sdl.SDL_JoystickAttachVirtual.argtypes = [ctypes.c_int] * 4
    sdl.SDL_JoystickOpen.restype = ctypes.c_void_p
    sdl.SDL_JoystickSetVirtualAxis.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int16]
    sdl.SDL_JoystickSetVirtualButton.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint8]
    sdl.SDL_JoystickClose.argtypes = [ctypes.c_void_p]
    sdl.SDL_GetError.restype = ctypes.c_char_p
    return sdl


class VirtualGamepad:
    """A pad with an Xbox pad's 6 axes and 11 buttons, all at rest, until :meth:`unplug`."""

    def __init__(self, axes: int = 6, buttons: int = 11):
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        pygame.display.init()
        pygame.joystick.init()
        self._sdl = _sdl()
        self.index = self._sdl.SDL_JoystickAttachVirtual(SDL_JOYSTICK_TYPE_UNKNOWN, axes, buttons, 0)
        assert self.index >= 0, self._sdl.SDL_GetError().decode()
        self._handle = self._sdl.SDL_JoystickOpen(self.index)

    def set_axis(self, axis: int, value: float) -> None:
        """``value`` in -1..1, as the pad's own int16 reading."""
        raw = min(round(value * AXIS_SCALE), AXIS_MAX)
        assert self._sdl.SDL_JoystickSetVirtualAxis(self._handle, axis, raw) == 0

    def set_button(self, button: int, pressed: bool) -> None:
        assert self._sdl.SDL_JoystickSetVirtualButton(self._handle, button, int(pressed)) == 0

    def unplug(self) -> None:
        if self._handle is not None:
            self._sdl.SDL_JoystickClose(self._handle)
            self._sdl.SDL_JoystickDetachVirtual(self.index)
            self._handle = None
