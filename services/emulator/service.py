"""The emulator: the WAM, its wrist F/T sensor, the BarrettHand and the scene, in PyBullet.

It stands in for the hardware: it serves WAM_STATE and WAM_FT at 500 Hz, ARM_STATE (the newest
WAM_STATE) and HAND_STATE at 50 Hz,
takes WAM_COMMAND torques (clipped to the limits, as libbarrett's driver does) and HAND_COMMAND,
and faults like the real arm (over-speed, command silence, absurd torque: the motors are then
shorted and damp the motion). The simulation-only channels let the experimenter build scenes
(SIM_CONTROL, answered on SIM_EVENT) and see the truth (SIM_TRUTH).
"""

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ait import msgs
from ait.runtime import Input, Periodic, Service, param
from services.emulator.hand import BarrettHand, hand_params
from services.emulator.safety import ACTIVE, Safety, SafetyLimits
from services.emulator.world import SceneError, World

OP_RESET, OP_SPAWN, OP_REMOVE, OP_PLACE = (msgs.sim_control_t.OP_RESET, msgs.sim_control_t.OP_SPAWN,
                                           msgs.sim_control_t.OP_REMOVE, msgs.sim_control_t.OP_PLACE)


NOISE_ROWS_PER_DRAW = 500  # the F/T noise of a second of steps
MAX_CATCH_UP_PERIODS = 5  # beyond a 10 ms stall the arm's time slows down rather than leap


def periods_due(now_us: int, simulated_to_us: int, period_us: int) -> int:
    """Control periods to simulate at a step that starts at ``now_us`` with the physics simulated to
    ``simulated_to_us``: one when on time (or late by less than half a period), one more for each
    deadline the runner skipped, at most ``MAX_CATCH_UP_PERIODS``."""
    return min(MAX_CATCH_UP_PERIODS, max(1, round((now_us + period_us - simulated_to_us) / period_us)))


@dataclass(frozen=True)
class EmulatorParams:
    scene: str = param("empty", "model-library scene loaded at start-up")
    start_pose: str = param("home", "named arm pose at start-up and on reset")
    substeps: int = param(1, "physics steps per 500 Hz control step")
    gui: bool = param(False, "open the PyBullet window to watch (real time only)")
    watchdog_s: float = param(0.05, "longest silence between WAM_COMMANDs before the arm faults")
    torque_fault_factor: float = param(3.0, "a torque command beyond this many times the limit faults")
    shorted_damping_factor: float = param(
        2.0, "damping of a shorted (idle or faulted) motor, in torque limit / velocity limit: its "
             "back-EMF matches the torque limit at 1/factor of the velocity limit")
    ft_noise_n: float = param(0.05, "standard deviation of the F/T force noise (torque: x 0.01 m)")


class Emulator(Service):
    """PyBullet WAM + BarrettHand + wrist F/T + scene: the hardware stand-in."""

    name = "emulator"
    Params = EmulatorParams
    inputs = (
        Input("WAM_COMMAND", "on_wam_command"),
        Input("HAND_COMMAND", "on_hand_command"),
        Input("SIM_CONTROL", "on_sim_control"),
    )
    outputs = ("WAM_STATE", "ARM_STATE", "WAM_FT", "HAND_STATE", "SIM_TRUTH", "SIM_EVENT")
    periodic = (
        Periodic("step", hz=500.0),
        Periodic("publish_arm", hz=50.0),
        Periodic("publish_hand", hz=50.0),
        Periodic("publish_truth", hz=50.0),
    )
    realtime_priority = 80  # the hardware's own loop, as a driver's would be

    def start(self, now: int) -> None:
        p = self.params
        self.world = World(control_hz=self.periodic[0].hz, substeps=p.substeps, gui=p.gui)
        limits = self.world.robot_limits
        self.safety = Safety(SafetyLimits(
            velocity_rad_s=limits.velocity_rad_s, torque_nm=limits.torque_nm,
            torque_fault_factor=p.torque_fault_factor, watchdog_s=p.watchdog_s,
            damping_nm_s=p.shorted_damping_factor * limits.torque_nm / limits.velocity_rad_s))
        self.hand = BarrettHand(hand_params(self.world.description.hand))
        self.commanded, self.commanded_utime = (0.0,) * 7, 0
        self.last_state_utime = self.last_state_before_reset = 0
        self.period_us = round(1e6 / self.periodic[0].hz)
        self.simulated_to_us = now  # the time the physics has been simulated to
        self.ctx.metrics.update(stale_commands=0)
        self.world.reset(p.scene, p.start_pose)
        # the 500 Hz messages, filled anew every step (publish encodes them at once)
        self._state_msg, self._ft_msg = msgs.wam_state_t(), msgs.wam_ft_t()
        self._ft_noise = self._noise_rows()

    def stop(self, now: int) -> None:
        self.world.close()

    # --- hardware channels ----------------------------------------------------------------------

    def on_wam_command(self, msg: msgs.wam_command_t, now: int) -> None:
        if 0 < msg.state_utime <= self.last_state_before_reset:
            # computed for the arm as it was before a reset moved it: applied (and activating the
            # idle arm) to the arm where it is now, its torques flung it into an over-speed fault
            self.ctx.metrics["stale_commands"] += 1
            return
        self.safety.on_command(now, msg.torque, msg.reset_fault)
        if not msg.reset_fault:
            self.commanded, self.commanded_utime = msg.torque, msg.utime

    def on_hand_command(self, msg: msgs.hand_command_t, now: int) -> None:
        self.hand.command(msg.mode, msg.value, msg.max_effort)

    def step(self, now: int, dt: float) -> None:
        q, qd = self.world.arm_state()
        self.safety.check(now, qd)
        motors = self.safety.motor_output(self.commanded, qd)
        applied_utime = self.commanded_utime if self.safety.state == ACTIVE else 0
        # periods the runner skipped (this step came late) pass for the arm too, under the same
        # command, as on hardware, whose time does not wait for its emulator
        periods = periods_due(now, self.simulated_to_us, self.period_us)
        for _ in range(periods):
            self.world.step(motors, self.hand)
        self.simulated_to_us += periods * self.period_us
        if self.simulated_to_us <= now:  # a stall longer than the catch-up: the arm's time slowed down
            self.simulated_to_us = now + self.period_us
        q, qd = self.world.arm_state()
        self.ctx.publish("WAM_STATE", self._wam_state(now, q, qd, motors.torque_nm, applied_utime))
        self.last_state_utime = now
        self.ctx.publish("WAM_FT", self._wam_ft(now))

    def publish_arm(self, now: int, dt: float) -> None:
        """The newest WAM_STATE again, for the services that look at the arm as often as this
        and need not wake for every state."""
        if self.last_state_utime:
            self.ctx.publish("ARM_STATE", self._state_msg)

    def publish_hand(self, now: int, dt: float) -> None:
        reading = self.world.hand_state()
        state = msgs.hand_state_t()
        state.utime = now
        state.spread = reading.spread_rad
        state.inner = reading.inner_rad
        state.outer = reading.outer_rad
        state.breakaway = list(self.hand.breakaway)
        state.pad_force = reading.pad_force_n
        self.ctx.publish("HAND_STATE", state)

    # --- simulation-only channels -----------------------------------------------------------------

    def on_sim_control(self, msg: msgs.sim_control_t, now: int) -> None:
        event = msgs.sim_event_t()
        event.utime, event.request_id = now, msg.request_id
        try:
            self._apply(msg)
            event.accepted = True
        except SceneError as exc:
            event.accepted, event.reason = False, str(exc)
        self.ctx.publish("SIM_EVENT", event)

    def publish_truth(self, now: int, dt: float) -> None:
        truth = msgs.sim_truth_t()
        truth.utime = now
        for body in self.world.truth():
            obj = msgs.sim_object_t()
            obj.name, obj.type = body.name, body.type
            obj.position, obj.orientation, obj.linear_velocity = body.position, body.orientation, body.velocity
            obj.touching_hand, obj.touching_table = body.touching_hand, body.touching_table
            truth.objects.append(obj)
        truth.num_objects = len(truth.objects)
        self.ctx.publish("SIM_TRUTH", truth)

    def _apply(self, msg: msgs.sim_control_t) -> None:
        pose = (np.asarray(msg.position), np.asarray(msg.orientation))
        if msg.op == OP_RESET:
            self.world.reset(msg.scene or self.params.scene, self.params.start_pose)
            self.safety = Safety(self.safety.limits)
            self.hand = BarrettHand(self.hand.params)
            self.commanded, self.commanded_utime = (0.0,) * 7, 0
            self.last_state_before_reset = self.last_state_utime
        elif msg.op == OP_SPAWN:
            self.world.spawn(msg.name, msg.type, *pose)
        elif msg.op == OP_REMOVE:
            self.world.remove(msg.name)
        elif msg.op == OP_PLACE:
            self.world.place(msg.name, *pose)

    # --- messages -------------------------------------------------------------------------------------

    def _wam_state(self, now: int, q: Sequence[float], qd: Sequence[float], applied: Sequence[float],
                   command_utime: int) -> msgs.wam_state_t:
        state = self._state_msg
        state.utime, state.command_utime = now, command_utime
        state.position, state.velocity, state.torque = q, qd, applied
        state.safety, state.safety_reason = self.safety.state, self.safety.reason
        return state

    def _wam_ft(self, now: int) -> msgs.wam_ft_t:
        force, torque = self.world.wrist_wrench()
        noise = next(self._ft_noise)
        ft = self._ft_msg
        ft.utime = now
        ft.force = [f + n for f, n in zip(force, noise[:3])]
        ft.torque = [t + 0.01 * n for t, n in zip(torque, noise[3:])]
        return ft

    def _noise_rows(self) -> Iterator[list[float]]:
        """The F/T noise, six numbers a step, drawn a second at a time: the same stream as six drawn
        every step (the emulator draws nothing else), for a fraction of the cost."""
        while True:
            yield from (self.ctx.rng.normal(size=(NOISE_ROWS_PER_DRAW, 6)) * self.params.ft_noise_n).tolist()
