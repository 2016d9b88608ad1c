"""Teleop from a gamepad and a keyboard, in lockstep, through real SDL devices: a virtual joystick
that SDL presents like a plugged-in pad, and key events in SDL's queue as a focused window gets
them (SDL's dummy video driver: no display here)."""

import math
import subprocess

import pygame
import pytest

from ait import msgs
from ait.config_error import EXIT_CONFIG
from ait.runtime import Lockstep, ParamError
from services.teleop import Teleop
from services.teleop.devices import DeviceUnavailable
from services.teleop.service import TeleopParams
from tests.fixtures.bus import ait_command
from tests.services.teleop.virtual_gamepad import VirtualGamepad

TICK_S = 0.02  # 50 Hz


@pytest.fixture
def pad():
    pad = VirtualGamepad()
    yield pad
    pad.unplug()


@pytest.fixture
def dummy_display(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")


class Running:
    """A teleop service in lockstep, its commands and heartbeats, one tick at a time."""

    def __init__(self, sim: Lockstep, params: TeleopParams):
        self.sim = sim
        sim.add(Teleop, params)
        self.commands, self.beats = [], []
        sim.tap("USER_COMMAND", lambda channel, data, now: self.commands.append(msgs.user_command_t.decode(data)))
        sim.tap("HEARTBEAT", lambda channel, data, now: self.beats.append(msgs.heartbeat_t.decode(data)))
        sim.start()

    def tick(self) -> msgs.user_command_t | None:
        """The command of the next tick, or None when it sent none."""
        sent = len(self.commands)
        self.sim.run_for(TICK_S)
        return self.commands[-1] if len(self.commands) > sent else None


def test_the_stick_and_bumpers_drive_the_command_at_the_rate(pad):
    with Lockstep() as sim:
        teleop = Running(sim, TeleopParams(device="gamepad", speed_m_s=0.2, joystick_index=pad.index))
        assert teleop.tick().velocity == (0.0, 0.0, 0.0), "at rest from the first tick"
        pad.set_axis(1, -1.0)  # left stick fully up: toward the table
        pad.set_button(5, True)  # right bumper: close
        moving = teleop.tick()
        pad.set_axis(1, 0.0)
        pad.set_axis(4, 0.05)  # right stick resting a little off centre: inside the dead zone
        pad.set_button(5, False)
        resting = teleop.tick()
    assert moving.velocity == (0.2, 0.0, 0.0) and moving.grasp_velocity == 1.0
    assert resting.velocity == (0.0, 0.0, 0.0) and resting.grasp_velocity == 0.0
    assert {c.source for c in teleop.commands} == {"gamepad"}
    assert {b.utime - a.utime for a, b in zip(teleop.commands, teleop.commands[1:])} == {20_000}


def test_an_unplugged_pad_silences_teleop_until_it_is_back(pad):
    with Lockstep() as sim:
        teleop = Running(sim, TeleopParams(device="gamepad", joystick_index=pad.index))
        pad.unplug()
        silent = [teleop.tick() for _ in range(5)]
        sim.run_for(1.0)
        unplugged_beat = teleop.beats[-1]
        replugged = VirtualGamepad()
        try:
            replugged.set_axis(0, 1.0)  # stick right: to the robot's right
            teleop.tick()
            back = teleop.tick()
        finally:
            replugged.unplug()
    assert silent == [None] * 5
    assert unplugged_beat.state == msgs.heartbeat_t.STATE_DEGRADED and unplugged_beat.detail == "gamepad unplugged"
    assert back.velocity == pytest.approx((0.0, -0.1, 0.0), abs=1e-5), "full right reads 32767 / 32768"


def test_a_missing_gamepad_stops_teleop_at_start_with_the_reason():
    pygame.joystick.init()
    absent = pygame.joystick.get_count()
    with Lockstep() as sim:
        sim.add(Teleop, TeleopParams(device="gamepad", joystick_index=absent))
        with pytest.raises(DeviceUnavailable, match=f"no gamepad at joystick index {absent}: SDL sees"):
            sim.start()


def test_ait_run_says_why_it_cannot_start_without_a_gamepad_and_exits():
    result = subprocess.run([*ait_command(), "run", "teleop", "--set", "device=gamepad",
                             "--set", "joystick_index=99", "--url", "memq://"],
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == EXIT_CONFIG
    assert "ait run: teleop: no gamepad at joystick index 99" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_pad_without_the_layouts_axes_is_refused_at_start():
    pad = VirtualGamepad(axes=2, buttons=4)
    try:
        with Lockstep() as sim:
            sim.add(Teleop, TeleopParams(device="gamepad", joystick_index=pad.index))
            with pytest.raises(DeviceUnavailable, match="has 2 axes and 4 buttons; the layout needs 5 and 6"):
                sim.start()
    finally:
        pad.unplug()


def press(key: int) -> None:
    pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=key, mod=0, unicode="", scancode=0))


def release(key: int) -> None:
    pygame.event.post(pygame.event.Event(pygame.KEYUP, key=key, mod=0, unicode="", scancode=0))


def test_held_keys_move_until_released(dummy_display):
    with Lockstep() as sim:
        teleop = Running(sim, TeleopParams(device="keyboard", speed_m_s=0.1, fine_scale=0.5))
        press(pygame.K_w)
        press(pygame.K_a)
        diagonal = teleop.tick()
        still_held = teleop.tick()
        release(pygame.K_a)
        press(pygame.K_LSHIFT)
        press(pygame.K_e)
        fine = teleop.tick()
        for key in (pygame.K_w, pygame.K_LSHIFT, pygame.K_e):
            release(key)
        stopped = teleop.tick()
    side = 0.1 / math.sqrt(2)
    assert diagonal.velocity == pytest.approx((side, side, 0.0)) and still_held.velocity == diagonal.velocity
    assert fine.velocity == (0.05, 0.0, 0.0) and fine.grasp_velocity == 1.0
    assert stopped.velocity == (0.0, 0.0, 0.0) and stopped.grasp_velocity == 0.0
    assert {c.source for c in teleop.commands} == {"keyboard"}


def test_losing_focus_lets_every_key_go(dummy_display):
    with Lockstep() as sim:
        teleop = Running(sim, TeleopParams(device="keyboard"))
        press(pygame.K_r)
        rising = teleop.tick()
        pygame.event.post(pygame.event.Event(pygame.WINDOWFOCUSLOST, window=None))
        unfocused = teleop.tick()
    assert rising.velocity == (0.0, 0.0, 0.1) and unfocused.velocity == (0.0, 0.0, 0.0)


def test_the_keyboard_without_a_display_is_refused_at_start(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "x11")
    monkeypatch.delenv("DISPLAY", raising=False)
    pygame.display.quit()  # SDL would keep the dummy driver that an earlier test started
    with Lockstep() as sim:
        sim.add(Teleop, TeleopParams(device="keyboard"))
        with pytest.raises(DeviceUnavailable, match="SDL cannot open one: .*use device=gamepad"):
            sim.start()


def test_an_unknown_device_is_refused():
    with pytest.raises(ParamError, match="device: 'mouse' is not one of script, keyboard, gamepad"):
        TeleopParams(device="mouse")
