"""The calibration experimenter: one block of the two-step calibration on the rig, in lockstep.

It stands where the assist stands (USER_COMMAND in, SERVO_TARGET out) and also instructs the
subject (TASK), because only it knows the current target. Per NEURAL_BINS bin it records the counts
with the ideal velocity at that moment, the only label a real rig has. Modes:

- ``watch`` (step 1): the arm moves itself toward the targets and the hand opens and closes; the
  subject is told WATCH.
- ``assist`` (step 2): the subject is told REACH and drives with the decoder; the decoded command
  reaches the servo with ``attenuation`` of its part off the ideal direction removed
  (ortho-impedance). Before each out trial the computer closes the hand, for the subject to open
  on the way, since TASK gives a reach no aperture to aim for.
- ``held_out`` (scoring): the trials of ``assist``, but the arm moves itself as in ``watch`` while
  the subject, told REACH, intends the motion; both steps' decoders are scored on these counts.

Calibration only: the rig's assistance is the assist service. It records in memory for the lockstep
run that hosts it (:mod:`ait.calibration.session`), so no compose service runs it in real time.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.bci.intention import ReachTask
from ait.direct_control import Wrist, direct_target
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose
from ait.runtime import Input, ParamError, Service, param
from services.calibration.trials import arrived, assisted, ideal_velocity, out_and_back

MODES = ("watch", "assist", "held_out")


@dataclass(frozen=True)
class CalibrationParams:
    mode: str = param("watch", f"the block: {', '.join(MODES)} (see the module docstring)")
    attenuation: float = param(0.0, "assist: share of the decoded command off the ideal direction removed, 0..1")
    n_targets: int = param(8, "out trials in the block, each followed by one back to the centre")
    centre_pose: str = param("neutral", "named arm pose whose grasp-frame position is the centre of the targets")
    min_radius_m: float = param(0.05, "nearest target from the centre")
    max_radius_m: float = param(0.15, "farthest target from the centre")
    peak_speed_m_s: float = param(0.15, "the ideal speed's ceiling")
    approach_time_constant_s: float = param(0.4, "near the target the ideal speed is distance / this")
    arrived_m: float = param(0.03, "the hand has arrived this close to its target")
    aperture_within: float = param(0.15, "and, when the arm moves itself, the aperture this close to its target")
    dwell_s: float = param(0.5, "after arriving the hand stays at the target this long, then the next trial")
    trial_timeout_s: float = param(5.0, "a trial not arrived by then is given up and the next one starts")
    close_s: float = param(1.2, "assist, held_out: the hand closes for this long before each out trial")
    settle_s: float = param(0.3, "the first trial starts this long after the first ARM_STATE: the subject's "
                                 "view of the arm is that late")

    def __post_init__(self):
        if self.mode not in MODES:
            raise ParamError(f"{self.mode!r} is not one of {', '.join(MODES)}", "mode")
        if not 0.0 <= self.attenuation <= 1.0:
            raise ParamError(f"must be within 0..1, not {self.attenuation}", "attenuation")
        if not 0.0 < self.min_radius_m <= self.max_radius_m:
            raise ParamError(f"must satisfy 0 < min_radius_m <= max_radius_m, not {self.min_radius_m}, "
                             f"{self.max_radius_m}", "min_radius_m")
        if self.n_targets < 1:
            raise ParamError(f"must be at least 1, not {self.n_targets}", "n_targets")


class Calibration(Service):
    """One calibration block: targets to the arm (or ortho-impedance on the decoder's command),
    instructions to the subject, and every bin recorded with its ideal velocity."""

    name = "calibration"
    Params = CalibrationParams
    inputs = (
        Input("NEURAL_BINS", "on_bins"),
        Input("USER_COMMAND", "on_command"),
        Input("ARM_STATE", "on_arm_state"),
        Input("HAND_STATE", "on_hand_state"),
    )
    outputs = ("SERVO_TARGET", "TASK")

    def start(self, now: int) -> None:
        p = self.params
        self.description = load_description()
        poses = self.description.arm.poses_rad
        if p.centre_pose not in poses:
            raise ParamError(f"{p.centre_pose!r} is not one of {', '.join(poses)}", "calibration.centre_pose")
        centre = grasp_pose(self.description, poses[p.centre_pose])
        self.wrist = Wrist(tuple(float(v) for v in Rotation.from_matrix(centre[:3, :3]).as_quat()), 0.5)
        self.reach = ReachTask(peak_speed_m_s=p.peak_speed_m_s, approach_time_constant_s=p.approach_time_constant_s)
        self.trials = out_and_back(centre[:3, 3], p.n_targets, p.min_radius_m, p.max_radius_m, self.ctx.rng,
                                   random_apertures=p.mode == "watch")
        self.inner_max_rad = self.description.hand.inner.upper_rad
        self.position_rad, self.aperture, self.first_state_us = None, 0.0, None
        self.index, self.trial_start_us, self.closing_until_us, self.dwell_until_us = -1, 0, None, None
        self.ideal = None  # this bin's ideal velocity while a trial runs
        self.counts, self.ideals = [], []
        self.ctx.metrics.update(trials=0, arrived=0, timed_out=0)

    @property
    def done(self) -> bool:
        return self.index >= len(self.trials)

    def recorded(self) -> tuple[np.ndarray, np.ndarray]:
        """(T, N) counts and (T, 4) ideal velocities of the block's bins, in order."""
        return np.array(self.counts), np.array(self.ideals)

    def on_arm_state(self, msg: msgs.wam_state_t, now: int) -> None:
        self.position_rad = msg.position
        if self.first_state_us is None:
            self.first_state_us = now

    def on_hand_state(self, msg: msgs.hand_state_t, now: int) -> None:
        self.aperture = float(np.mean(msg.inner)) / self.inner_max_rad

    def on_bins(self, msg: msgs.neural_bins_t, now: int) -> None:
        if self.position_rad is None or self.done:
            return
        if self.index < 0:
            if now < self.first_state_us + round(self.params.settle_s * 1e6):
                return
            self._next_trial(now)
        if self.closing_until_us is not None:
            self._drive(np.array([0.0, 0.0, 0.0, 1.0]), msg.utime, now)
            if now >= self.closing_until_us:
                self.closing_until_us = None
                self._instruct(msgs.task_t.ACTION_REACH, now)
            self.ideal = None
            return
        hand_m = grasp_pose(self.description, np.array(self.position_rad))[:3, 3]
        trial = self.trials[self.index]
        self.ideal = ideal_velocity(self.reach, hand_m, self.aperture, trial)
        self.counts.append(np.frombuffer(msg.counts, dtype="<i2").astype(np.int64))
        self.ideals.append(self.ideal)
        if self.params.mode != "assist":
            self._drive(self.ideal, msg.utime, now)
        self._judge(hand_m, trial, now)

    def _judge(self, hand_m: np.ndarray, trial, now: int) -> None:
        """Arrived: hold there for dwell_s, then the next trial; not arrived in time: the next trial."""
        p = self.params
        if self.dwell_until_us is not None:
            if now >= self.dwell_until_us:
                self._next_trial(now)
            return
        aperture_within = np.inf if p.mode == "assist" else p.aperture_within
        if arrived(hand_m, self.aperture, trial, within_m=p.arrived_m, aperture_within=aperture_within):
            self.ctx.metrics["arrived"] += 1
            self.dwell_until_us = now + round(p.dwell_s * 1e6)
        elif now - self.trial_start_us >= round(p.trial_timeout_s * 1e6):
            self.ctx.metrics["timed_out"] += 1
            self._next_trial(now)

    def on_command(self, msg: msgs.user_command_t, now: int) -> None:
        if self.params.mode == "assist" and self.ideal is not None and not self.done:
            decoded = np.append(msg.velocity, msg.grasp_velocity)
            self._drive(assisted(decoded, self.ideal, self.params.attenuation), msg.utime, now)

    def _next_trial(self, now: int) -> None:
        self.index += 1
        self.ctx.metrics["trials"] = self.index
        self.trial_start_us, self.ideal, self.dwell_until_us = now, None, None
        if self.done:
            self._instruct(msgs.task_t.ACTION_REST, now)
        elif self.params.mode == "watch":
            if self.index == 0:
                self._instruct(msgs.task_t.ACTION_WATCH, now)
        elif self.trials[self.index].out:
            self.closing_until_us = now + round(self.params.close_s * 1e6)
            self._instruct(msgs.task_t.ACTION_REST, now)
        else:
            self._instruct(msgs.task_t.ACTION_REACH, now)

    def _instruct(self, action: int, now: int) -> None:
        task = msgs.task_t()
        task.utime, task.trial_id, task.action = now, max(self.index, 0), action
        if action == msgs.task_t.ACTION_REACH:
            self.trial_start_us = now
            task.destination = self.trials[self.index].target_m.tolist()
        self.ctx.publish("TASK", task)

    def _drive(self, velocity: np.ndarray, cause_utime: int, now: int) -> None:
        """Velocity (m/s) and grasp velocity to the servo as direct control would pass them."""
        command = msgs.user_command_t()
        command.utime, command.velocity, command.grasp_velocity = cause_utime, velocity[:3].tolist(), float(
            np.clip(velocity[3], -1.0, 1.0))
        command.source = "calibration"
        self.ctx.publish("SERVO_TARGET", direct_target(command, self.wrist, "free", now))
