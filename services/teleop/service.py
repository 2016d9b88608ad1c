"""Teleop: USER_COMMAND from a script, a keyboard or a gamepad instead of a BCI, with the decoder's
meaning (end-effector velocity in m/s, grasp velocity in -1..1), its rate and a source that names
the device.

``device=script`` plays a file of timed segments from the service's start (bench runs, demos,
tests of everything downstream of the decoder); at its end it starts over, or the service falls
silent and the servo's deadman stops the arm. ``device=keyboard`` and ``device=gamepad`` are read
once per tick and send what is held at that moment, stamped with the tick's time as the input's;
nothing held sends zero velocity, so the arm holds still under an attentive operator. A gamepad
that is unplugged silences the service (the deadman stops the arm) and reports DEGRADED until it
is back. A device that is missing at start stops the service with the reason.
"""

from collections.abc import Callable
from dataclasses import dataclass

from ait import msgs
from ait.runtime import ParamError, Periodic, Service, param
from ait.validation import MAX_USER_SPEED_M_S
from services.teleop.devices import Gamepad, Keyboard
from services.teleop.mapping import Command, GamepadLayout, command_from_gamepad, command_from_keys
from services.teleop.script import load_script

DEVICES = ("script", "keyboard", "gamepad")


@dataclass(frozen=True)
class TeleopParams:
    device: str = param("script", f"where the commands come from: {', '.join(DEVICES)}")
    rate_hz: float = param(50.0, "commands per second: 50 or 33.3333333 (20 or 30 ms, like the bins)")
    script_path: str = param("", "script: YAML list of segments {duration_s, velocity_m_s: [x, y, z], grasp}")
    loop: bool = param(True, "script: start over at its end; false: stop sending")
    speed_m_s: float = param(0.1, "keyboard, gamepad: end-effector speed with a key held or the stick fully out")
    fine_scale: float = param(0.3, "keyboard: speed factor while Shift is held")
    grasp_speed: float = param(1.0, "keyboard, gamepad: grasp velocity (0..1) while close or open is held")
    deadzone: float = param(0.1, "gamepad: stick deflection (0..1) read as rest")
    joystick_index: int = param(0, "gamepad: SDL joystick index")
    gamepad_axes: tuple[int, int, int] = param((1, 0, 4), "gamepad: axes for x, y, z (SDL Xbox layout: "
                                               "left stick up/down, left/right; right stick up/down)")
    gamepad_signs: tuple[float, float, float] = param((-1.0, -1.0, -1.0), "gamepad: sign of each axis "
                                                      "(SDL axes grow right and down)")
    close_button: int = param(5, "gamepad: button held to close the hand (Xbox layout: right bumper)")
    open_button: int = param(4, "gamepad: button held to open the hand (Xbox layout: left bumper)")

    def __post_init__(self):
        if self.device not in DEVICES:
            raise ParamError(f"{self.device!r} is not one of {', '.join(DEVICES)}", "device")
        if not 0 < self.speed_m_s <= MAX_USER_SPEED_M_S:
            raise ParamError(f"must be in (0, {MAX_USER_SPEED_M_S}], got {self.speed_m_s}", "speed_m_s")
        for name in ("fine_scale", "grasp_speed"):
            if not 0 < getattr(self, name) <= 1:
                raise ParamError(f"must be in (0, 1], got {getattr(self, name)}", name)
        if not 0 <= self.deadzone < 1:
            raise ParamError(f"must be in [0, 1), got {self.deadzone}", "deadzone")


class Teleop(Service):
    """Sends USER_COMMAND from a script, a keyboard or a gamepad."""

    name = "teleop"
    Params = TeleopParams
    outputs = ("USER_COMMAND",)
    periodic = (Periodic("tick", hz="rate_hz"),)

    def start(self, now: int) -> None:
        self.ctx.metrics.update(commands=0)
        self.device = None
        self.read: Callable[[int], Command | None] = getattr(self, f"_open_{self.params.device}")(now)

    def tick(self, now: int, dt: float) -> None:
        command = self.read(now)
        if command is None:
            return
        self.ctx.metrics["commands"] += 1
        self.ctx.publish("USER_COMMAND", user_command(now, command, self.params.device))

    def stop(self, now: int) -> None:
        if self.device:
            self.device.close()

    def _open_script(self, now: int) -> Callable[[int], Command | None]:
        if not self.params.script_path:
            raise ParamError("is empty; give a YAML script (--set script_path=PATH)", "teleop.script_path")
        script = load_script(self.params.script_path)
        self.ctx.metrics.update(loops=0)

        def read(tick_us: int) -> Command | None:
            loops, elapsed_us = divmod(tick_us - now, script.duration_us)
            if loops and not self.params.loop:
                return None
            self.ctx.metrics["loops"] = loops
            return script.segment_at(elapsed_us).command
        return read

    def _open_keyboard(self, now: int) -> Callable[[int], Command]:
        p = self.params
        self.device = Keyboard("ait teleop: W/S A/D R/F move, E close, Q open, Shift fine")
        self.ctx.log.info("teleop: keyboard window open; keys count while it has focus")
        return lambda tick_us: command_from_keys(self.device.read(), p.speed_m_s, p.grasp_speed, p.fine_scale)

    def _open_gamepad(self, now: int) -> Callable[[int], Command | None]:
        p = self.params
        layout = GamepadLayout(p.gamepad_axes, p.gamepad_signs, p.close_button, p.open_button)
        self.device = Gamepad(p.joystick_index, layout.axes_needed, layout.buttons_needed)
        self.ctx.log.info("teleop: gamepad %r", self.device.name)
        self.ctx.metrics.update(disconnects=0)
        self.connected = True

        def read(tick_us: int) -> Command | None:
            state = self.device.read()
            self._connected(state is not None)
            return None if state is None else command_from_gamepad(*state, layout, p.deadzone, p.speed_m_s,
                                                                   p.grasp_speed)
        return read

    def _connected(self, connected: bool) -> None:
        """Reports the gamepad going and coming back, once each."""
        if connected == self.connected:
            return
        self.connected = connected
        if connected:
            self.ctx.log.info("teleop: gamepad back, sending again")
            self.ctx.set_state(msgs.heartbeat_t.STATE_RUNNING)
        else:
            self.ctx.metrics["disconnects"] += 1
            self.ctx.log.warning("teleop: gamepad unplugged; not sending until it is back")
            self.ctx.set_state(msgs.heartbeat_t.STATE_DEGRADED, "gamepad unplugged")


def user_command(now: int, command: Command, source: str) -> msgs.user_command_t:
    msg = msgs.user_command_t()
    msg.utime = now
    msg.velocity = command.velocity_m_s
    msg.grasp_velocity = command.grasp
    msg.source = source
    return msg
