"""The WAM's safety module, as the emulator plays it: when the motors may follow commands.

Like the real arm, the emulator faults on a joint over its velocity limit, on a command far beyond
the torque limits, and when commands stop coming (the watchdog); a faulted or idle WAM has its
motors shorted, which damps motion rather than holding it, so an arm without a controller sinks
slowly instead of falling. A reset clears a fault; the next command activates the motors again.
"""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ait import msgs

ACTIVE = msgs.wam_state_t.SAFETY_ACTIVE
IDLE = msgs.wam_state_t.SAFETY_IDLE
FAULT_VELOCITY = msgs.wam_state_t.SAFETY_FAULT_VELOCITY
FAULT_TIMEOUT = msgs.wam_state_t.SAFETY_FAULT_TIMEOUT
FAULT_TORQUE = msgs.wam_state_t.SAFETY_FAULT_TORQUE
FAULTS = (FAULT_VELOCITY, FAULT_TIMEOUT, FAULT_TORQUE)


@dataclass(frozen=True)
class SafetyLimits:
    velocity_rad_s: np.ndarray  # (7,) hardware velocity limits
    torque_nm: np.ndarray  # (7,) torque limits: commands are clipped to them
    torque_fault_factor: float  # a command beyond factor x limit faults the arm
    watchdog_s: float  # longest silence between commands while active
    damping_nm_s: np.ndarray  # (7,) shorted-motor damping, tau = -damping * qd


class MotorOutput(NamedTuple):  # a tuple: one is made every 500 Hz step
    """The motors' torques (N m, J1..J7). Shorted, they only oppose motion: the physics applies
    them as a brake of that strength, since an explicit damping torque on a light joint (the
    wrist) would overshoot and go unstable at the physics step."""

    torque_nm: list[float]
    shorted: bool


class Safety:
    """Decides, every physics step, whether the motors follow the command or are shorted.

    It works on plain floats: on seven numbers, each numpy call costs more than the arithmetic, and
    comparisons, clipping and products come out the same."""

    def __init__(self, limits: SafetyLimits):
        self.limits = limits
        self.state = IDLE
        self.reason = ""
        self._last_command_us: int | None = None
        # worked out once: these run at 500 Hz
        self._velocity_rad_s = limits.velocity_rad_s.tolist()
        self._fault_torque_nm = (limits.torque_fault_factor * limits.torque_nm).tolist()
        self._low_torque_nm, self._high_torque_nm = (-limits.torque_nm).tolist(), limits.torque_nm.tolist()
        self._minus_damping = (-limits.damping_nm_s).tolist()
        self._watchdog_us = limits.watchdog_s * 1e6

    def on_command(self, now: int, torque: Sequence[float], reset: bool) -> None:
        """A command arrived: a reset clears a fault; otherwise it activates an idle arm, or faults
        it when it asks for far more torque than the motors have."""
        self._last_command_us = now
        if reset:
            self.state, self.reason = IDLE, ""
            return
        if self.state in FAULTS:
            return
        for joint, (tau, most) in enumerate(zip(torque, self._fault_torque_nm)):
            if abs(tau) > most:
                return self._fault(FAULT_TORQUE, f"J{joint + 1} commanded {tau:.1f} N m")
        self.state = ACTIVE

    def check(self, now: int, velocity: Sequence[float]) -> None:
        """Called every physics step with the measured joint velocities."""
        if self.state == ACTIVE and (now - self._last_command_us) > self._watchdog_us:
            self._fault(FAULT_TIMEOUT, f"no WAM_COMMAND for {(now - self._last_command_us) / 1e3:.0f} ms")
        if self.state in FAULTS:
            return
        for joint, (speed, limit) in enumerate(zip(velocity, self._velocity_rad_s)):
            if abs(speed) > limit:
                return self._fault(FAULT_VELOCITY, f"J{joint + 1} at {speed:.2f} rad/s (limit {limit:.2f})")

    def motor_output(self, commanded: Sequence[float], velocity: Sequence[float]) -> MotorOutput:
        """What the motors apply: the clipped command when active, shorted-motor damping otherwise
        (back-EMF, which no current limit bounds)."""
        if self.state == ACTIVE:
            return MotorOutput([min(max(tau, low), high) for tau, low, high
                                in zip(commanded, self._low_torque_nm, self._high_torque_nm)], shorted=False)
        return MotorOutput([damping * speed for damping, speed in zip(self._minus_damping, velocity)], shorted=True)

    def _fault(self, state: int, reason: str) -> None:
        self.state, self.reason = state, reason
