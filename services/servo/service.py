"""The servo: SERVO_TARGET to WAM torques at 500 Hz (one WAM_COMMAND per WAM_STATE) and to
BarrettHand commands at 50 Hz.

A target that arrives between two states does the last step again from where it started, and sends
its torques at once: the arm applies the newest command at its next step, so the user's command
moves the arm up to a period (2 ms) sooner than at the next state's step.

Every step: the goal pose moves by the target's modes; the twist from the reference pose to it is
cut at the workspace box and turned into joint velocities by damped least squares, with the
nullspace objectives and the compliant yield added; the joint limits shape the result, which is
integrated into the joint reference; a joint-velocity PI loop with gravity compensation makes the
arm follow, with the torque that gives the reference's acceleration (the arm's inertia M(q) times
it, within the acceleration limits, smoothed) fed forward, and stalled joints let go. The
algorithms live in their own modules; this one wires them.

A faulted arm is cleared by the command's ``reset_fault``: for a watchdog fault by the servo itself
where ``clear_watchdog_faults`` allows, for any fault at an operator's request (OPERATOR,
``ait rig reset``); either way the arm is taken up from where it is. A standby servo beside the
active one (``standby``, the rig's ``servo_standby``) listens, and takes the arm up from where it is,
moving as it moves, when the active one's commands stop (:mod:`.role`).
"""

from dataclasses import dataclass

import numpy as np

from ait import msgs
from ait.contract import ARM_FAULTS
from ait.robot.description import load_description
from ait.robot.kinematics import (
    flange_pose,
    frames_gravity_torques,
    frames_mass_matrix,
    grasp_pose,
    link_frames,
    point_jacobian,
)
from ait.runtime import Input, Periodic, Service
from services.servo.compliance import UnknownProfile, find_profile, unwanted_force, world_force, yield_velocity
from services.servo.goal import POSE, ROTATION, TRANSLATION, Gains, axis_commands, follow, slowed
from services.servo.hand import hand_motors
from services.servo.joint_control import JointLoop, StallDetector
from services.servo.limits import (
    box_scale,
    clip_to_box,
    clip_to_joint_range,
    joint_velocities_in_range,
    limit_acceleration,
    scale_to_speed_limits,
)
from services.servo.nullspace import away_from_table, toward_pose
from services.servo.params import ServoParams, StandbyServoParams
from services.servo.payload import Payload
from services.servo.role import Role

WAM = msgs.wam_state_t
CONTROL_PERIOD_S = 0.002  # WAM_STATE's period: the first step's dt
# a state further from the last than the arm's watchdog (50 ms: it has faulted meanwhile, and is
# taken up again from where it is), or not after it (a spoofed or replayed stamp), moves the
# reference by one period, not by the gap
MAX_STEP_S = 0.05
CONTACT_QUIET_S = 0.1  # no inertial feedforward until the reference has not yielded to a contact for this long


class Servo(Service):
    """Task-space servo with nullspace objectives, limits, compliance and joint PI control."""

    name = "servo"
    Params = ServoParams
    inputs = (
        Input("SERVO_TARGET", "on_target"),
        Input("WAM_STATE", "on_wam_state"),
        Input("WAM_FT", "on_wam_ft"),
        Input("HAND_STATE", "on_hand_state"),
        Input("OPERATOR", "on_operator"),
    )
    outputs = ("WAM_COMMAND", "HAND_COMMAND")
    periodic = (Periodic("publish_hand", hz=50.0),)
    realtime_priority = 70  # the 500 Hz control loop, just below the hardware it drives

    def start(self, now: int) -> None:
        p = self.params
        self.description = load_description()
        arm = self.description.arm
        self.grasp2flange = np.linalg.inv(flange_pose(self.description, arm.neutral_rad)) @ grasp_pose(
            self.description, arm.neutral_rad)
        self.loop = JointLoop(np.array(p.velocity_gains_n_m_s), np.array(p.integral_gains_n_m),
                              arm.pid_torque_limits_n_m, arm.motor_torque_limits_n_m)
        self.stall = StallDetector(p.stall_fraction * arm.pid_torque_limits_n_m, p.stall_ramp_s, p.stall_release_rad_s)
        self.weights = np.repeat([p.translation_weight, p.rotation_weight_m2], 3)
        self.box = (np.array(p.workspace_lower_m), np.array(p.workspace_upper_m))
        self.joint_range = (arm.position_limits_rad[:, 0] + p.joint_margin_rad,
                            arm.position_limits_rad[:, 1] - p.joint_margin_rad)
        self.speed_limits = np.array(p.velocity_fractions) * arm.velocity_limits_rad_s
        self.accel_limits = np.array(p.acceleration_limits_rad_s2)
        self.slowdown_us, self.timeout_us = p.deadman_slowdown_s * 1e6, p.deadman_timeout_s * 1e6
        self.gains = (Gains(p.pose_gain_per_s, p.leash_m), Gains(p.pose_gain_per_s, p.leash_rad))
        self.profile = find_profile(p.default_profile)
        self.target: msgs.servo_target_t | None = None
        self.target_us = 0
        self.refusing = False
        self.sensor_force = np.zeros(3)
        self.payload = Payload(p.grip_contact_n, p.grip_fingers, p.max_payload_kg, p.payload_time_constant_s)
        self.arm_flange_rotation: np.ndarray | None = None  # of the measured arm, to read the F/T at a grasp
        self.q_ref: np.ndarray | None = None  # set with the goals and the velocity command by _anchor
        self.qd_command = self.goal_position = self.goal_rotation = self.acceleration = None
        self.yielded_us = -(2**62)  # when the reference last yielded to a contact
        self.last_state_us: int | None = None
        self.last_step: _Step | None = None
        self.arm_fault = ""  # the arm's safety_reason while it is faulted
        self.operator_reset = ""  # who asked for the fault to be cleared, until the arm is back
        self.clearing = ""  # the metric that counts the clearing under way
        self.role = Role(p.standby, round(p.takeover_after_s * 1e6))
        self.ctx.metrics.update(targets=0, targets_refused=0, stopped=1.0, deadman_stops=0, stalled_joints=0,
                                box_guarded_steps=0, nonfinite_torques=0, state_gaps=0, watchdog_faults_cleared=0,
                                operator_resets=0, commanding=0, takeovers=0, stepped_back=0)

    # --- inputs -------------------------------------------------------------------------------------

    def on_target(self, msg: msgs.servo_target_t, now: int) -> None:
        try:
            self.profile = self._checked_profile(msg)
        except (ValueError, UnknownProfile) as exc:
            self.ctx.metrics["targets_refused"] += 1
            if not self.refusing:  # one line per run of refusals
                self.ctx.log.warning("refusing targets, keeping the last safe one: %s", exc.args[0])
            self.refusing = True
            return
        self.refusing = False
        self.target, self.target_us = msg, now
        self.commands = axis_commands(msg)
        self.ctx.metrics["targets"] += 1
        step = self.last_step
        if step is not None and now - step.now < CONTROL_PERIOD_S * 1e6:  # before the arm's next step
            self._restore(step)
            self._step(step.state, step.now, step.dt, now)

    def on_wam_ft(self, msg: msgs.wam_ft_t, now: int) -> None:
        self.sensor_force = np.array(msg.force)

    def on_hand_state(self, msg: msgs.hand_state_t, now: int) -> None:
        if self.arm_flange_rotation is not None:  # the F/T cannot be read in the world before the arm is
            self.payload.update(msg, world_force(self.sensor_force, self.arm_flange_rotation))

    def on_operator(self, msg: msgs.operator_command_t, now: int) -> None:
        if not self.arm_fault:
            self.ctx.log.info("servo: %s asks to reset the arm's fault, but the arm is not faulted", msg.operator_name)
            return
        self.ctx.log.warning("servo: %s resets the arm's fault (%s)", msg.operator_name, self.arm_fault)
        self.operator_reset = msg.operator_name

    def on_wam_state(self, msg: msgs.wam_state_t, now: int) -> None:
        if not self._commands(msg):
            self.last_state_us, self.last_step = msg.utime, None
            return
        # the arm's own sampling interval, not the arrivals' (which jitter with the bus and the
        # scheduler): the reference moves with the time the arm moved in
        dt = CONTROL_PERIOD_S if self.last_state_us is None else (msg.utime - self.last_state_us) / 1e6
        if not 0.0 < dt <= MAX_STEP_S:
            self.ctx.metrics["state_gaps"] += 1
            dt = CONTROL_PERIOD_S
        self.last_state_us = msg.utime
        self.last_step = self._saved(msg, now, dt)
        self._step(msg, now, dt, now)

    def _step(self, msg: msgs.wam_state_t, now: int, dt: float, utime: int) -> None:
        """One control step for the state ``msg`` at ``now``, its WAM_COMMAND stamped ``utime``."""
        q, qd = np.array(msg.position), np.array(msg.velocity)
        if msg.safety != msgs.wam_state_t.SAFETY_ACTIVE or self.q_ref is None:
            self._anchor(q)  # idle or faulted: the motors do not follow; start again from where the arm is
        self._report_arm(msg)
        frames, arm_frames = link_frames(self.description, np.array([self.q_ref, q]))  # the reference's, the arm's
        self.arm_flange_rotation = arm_frames[-1, :3, :3]
        previous = self.qd_command
        qd_command, yielding = self._joint_velocities(frames, q, now, dt)
        if yielding:
            self.yielded_us = now
        self.acceleration = self._smoothed_acceleration(previous, qd_command, dt, now)
        payload_kg = self.payload.mass_kg
        gravity = frames_gravity_torques(self.description, arm_frames, payload_kg=payload_kg)
        inertial = frames_mass_matrix(self.description, arm_frames, payload_kg) @ self.acceleration
        torque = self.loop.torques(qd_command, qd, self.q_ref - q, gravity, inertial, self.stall.scale)
        if not np.isfinite(torque).all():  # a numerical blow-up: hold the arm up, and start again from it
            self.ctx.metrics["nonfinite_torques"] += 1
            self._anchor(q)
            torque = np.where(np.isfinite(gravity), gravity, 0.0)
        command = msgs.wam_command_t()
        command.utime = utime
        command.cause_utime = self.target.cause_utime if self.target else 0
        command.state_utime = msg.utime
        command.torque = torque.tolist()
        command.reset_fault = self._clears_fault(msg)  # the arm goes idle, and follows the next command
        self.ctx.publish("WAM_COMMAND", command)
        self.role.sent_command(utime)

    def publish_hand(self, now: int, dt: float) -> None:
        if not self.role.commanding:
            return
        motors = hand_motors(None if self._stopping(now) else self.target, self.description.hand.inner.velocity_rad_s)
        command = msgs.hand_command_t()
        command.utime = now
        command.cause_utime = self.target.cause_utime if self.target else 0
        command.mode, command.value, command.max_effort = motors.modes, motors.values, motors.efforts
        self.ctx.publish("HAND_COMMAND", command)

    # --- the control step ---------------------------------------------------------------------------

    def _joint_velocities(self, frames: np.ndarray, q: np.ndarray, now: int, dt: float) -> tuple[np.ndarray, bool]:
        """The joint velocity command of this step, integrated into the reference (whose DH ``frames`` these
        are), and whether it yields to a contact."""
        p = self.params
        pose = frames[-1] @ self.grasp2flange
        jac = point_jacobian(frames, pose[:3, 3])
        stopping = self._stopping(now)
        if stopping and not self.ctx.metrics["stopped"] and self.target is not None:
            self.ctx.metrics["deadman_stops"] += 1  # the targets stopped coming (a late one, or a dead upstream)
        self.ctx.metrics["stopped"] = float(stopping)
        if stopping:
            self.goal_position, self.goal_rotation = pose[:3, 3], pose[:3, :3]
        twist = np.zeros(6) if stopping else self._twist(pose, dt, self._freshness(now))
        twist[:3] = clip_to_box(pose[:3, 3], twist[:3], *self.box, p.workspace_decel_m_s2, p.workspace_return_per_s)
        secondary = np.zeros(7) if stopping else (
            toward_pose(self.q_ref, self.description.arm.neutral_rad, p.neutral_gain_per_s)
            + away_from_table(frames, p.table_height_m, p.elbow_margin_m, p.elbow_gain_per_m_s))
        qd = joint_velocities_in_range(jac, twist, self.weights, p.damping_m2, secondary, self.q_ref,
                                       *self.joint_range, self.accel_limits, p.workspace_return_per_s)
        contact = world_force(self.sensor_force, frames[-1][:3, :3]) - self.payload.weight_n
        force = unwanted_force(contact, self.profile)
        yielding = bool(np.count_nonzero(force))  # inside the deadband, as in most steps, nothing yields
        if yielding:
            yield_qd = yield_velocity(jac[:3], force, p.compliance_gain_rad_s_per_n_m * self.profile.gain_scale)
            self._move_goals(jac @ yield_qd * dt)
            qd = clip_to_joint_range(self.q_ref, qd + yield_qd, *self.joint_range, self.accel_limits,
                                     p.workspace_return_per_s)
        qd = scale_to_speed_limits(qd, self.speed_limits)
        recovered = self.stall.update(self.loop.integral_torques(self.q_ref - q), qd, dt)
        qd = limit_acceleration(qd, self.qd_command, self.accel_limits, dt)
        if self.stall.engaged:  # a joint stalled or recovering (a recovery leaves its torque ramping up)
            self.q_ref[recovered] = q[recovered]  # drop the wound-up lead
            stalled = self.stall.stalled
            qd[stalled] = 0.0  # a stalled joint's reference waits where it stalled
            self.ctx.metrics["stalled_joints"] = int(stalled.sum())
        guard = box_scale(pose[:3, 3], jac[:3] @ qd, *self.box, p.workspace_decel_m_s2, p.workspace_tolerance_m)
        if guard < 1.0:
            qd = qd * guard
            self.ctx.metrics["box_guarded_steps"] += 1
        self.qd_command = qd
        self.q_ref = self.q_ref + qd * dt
        return qd, yielding

    def _smoothed_acceleration(self, previous: np.ndarray, qd_command: np.ndarray, dt: float, now: int) -> np.ndarray:
        """The reference's acceleration in this step, within the limits, smoothed; none in the first
        step from the arm (it started from the measured velocity, which is not the reference's), and
        none in contact: while the reference yields, or did within ``contact_quiet_s`` (the yield
        follows the F/T's force, so its acceleration is the force's derivative; fed back through the
        sensor, and on and off at the deadband's edge, it made a push on the table ring)."""
        if self.acceleration is None:
            return np.zeros(7)
        free = now - self.yielded_us > CONTACT_QUIET_S * 1e6
        acceleration = np.clip((qd_command - previous) / dt, -self.accel_limits, self.accel_limits) if free \
            else np.zeros(7)
        share = min(1.0, dt / self.params.feedforward_time_constant_s)
        return self.acceleration + (acceleration - self.acceleration) * share

    def _twist(self, pose: np.ndarray, dt: float, share: float) -> np.ndarray:
        """The twist toward the goal, which moves with the target (see ``goal.follow``) at ``share`` of its speed."""
        translation, rotation = self.commands if share == 1.0 else (slowed(command, share) for command in self.commands)
        self.goal_position, linear = follow(TRANSLATION, translation, self.goal_position, pose[:3, 3], self.gains[0],
                                            dt)
        self.goal_rotation, angular = follow(ROTATION, rotation, self.goal_rotation, pose[:3, :3], self.gains[1], dt)
        return np.concatenate([linear, angular])

    def _move_goals(self, displacement: np.ndarray) -> None:
        """The goals go along with the compliant yield: a held pose is let go of, not pushed back to."""
        self.goal_position = TRANSLATION.moved(self.goal_position, displacement[:3])
        self.goal_rotation = ROTATION.moved(self.goal_rotation, displacement[3:])

    def _commands(self, msg: msgs.wam_state_t) -> bool:
        """Whether this servo commands the arm at this state; taking it, from where and as it moves."""
        change = self.role.update(msg.utime, msg.command_utime)
        if change:
            self.ctx.log.warning("%s: %s", self.name, change)
            self.ctx.metrics["takeovers" if self.role.commanding else "stepped_back"] += 1
            self.ctx.metrics["commanding"] = int(self.role.commanding)
            if self.role.commanding and msg.command_utime:  # from another servo: go on as the arm moves
                self._anchor(np.array(msg.position), np.array(msg.velocity))
        return self.role.commanding

    def _clears_fault(self, msg: msgs.wam_state_t) -> bool:
        """Whether this command clears the arm's fault; every command does until the arm is back
        (a target's redone step replaces the command that carried it)."""
        if msg.safety not in ARM_FAULTS:
            return False
        if self.operator_reset:
            self.clearing = "operator_resets"
        elif msg.safety == WAM.SAFETY_FAULT_TIMEOUT and self.params.clear_watchdog_faults:
            self.clearing = "watchdog_faults_cleared"
        else:
            return False
        return True

    def _report_arm(self, msg: msgs.wam_state_t) -> None:
        fault = msg.safety_reason if msg.safety in ARM_FAULTS else ""
        if self.arm_fault and not fault:  # the arm is back
            if self.clearing:
                self.ctx.metrics[self.clearing] += 1
            self.clearing = self.operator_reset = ""
        self.arm_fault = fault
        if msg.safety_reason:
            self.ctx.set_state(msgs.heartbeat_t.STATE_DEGRADED, f"arm faulted: {msg.safety_reason}")
        else:
            self.ctx.set_state(msgs.heartbeat_t.STATE_RUNNING)

    def _stopping(self, now: int) -> bool:
        """The deadman: no valid target for the timeout (or none yet). The arm brakes within the
        acceleration limits and holds the pose where it stops."""
        return self.target is None or now - self.target_us > self.timeout_us

    def _freshness(self, now: int) -> float:
        """The share of its speed the target is followed at: all of it until ``deadman_slowdown_s``, then
        less and less, to none at the deadman's timeout. A stop that starts when the timeout ends takes
        the timeout plus the braking; this one brakes from the slowdown on."""
        age_us, slowdown_us, timeout_us = now - self.target_us, self.slowdown_us, self.timeout_us
        if age_us <= slowdown_us:
            return 1.0
        return max(0.0, (timeout_us - age_us) / (timeout_us - slowdown_us))  # not called past the timeout

    def _saved(self, msg: msgs.wam_state_t, now: int, dt: float) -> "_Step":
        return _Step(msg, now, dt, None if self.q_ref is None else self.q_ref.copy(), self.qd_command,
                     self.acceleration, self.yielded_us, self.goal_position, self.goal_rotation, self.stall.copy())

    def _restore(self, step: "_Step") -> None:
        self.q_ref = None if step.q_ref is None else step.q_ref.copy()
        self.qd_command, self.acceleration, self.yielded_us = step.qd_command, step.acceleration, step.yielded_us
        self.goal_position, self.goal_rotation = step.goal_position, step.goal_rotation
        self.stall = step.stall.copy()

    def _anchor(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        """Reference, goal and commanded velocity set to the measured arm, at rest unless ``qd``; the
        reference's acceleration not known yet."""
        self.q_ref, self.qd_command = q.copy(), np.zeros(7) if qd is None else qd.copy()
        self.acceleration = None
        pose = grasp_pose(self.description, q)
        self.goal_position, self.goal_rotation = pose[:3, 3], pose[:3, :3]

    def _checked_profile(self, msg: msgs.servo_target_t):
        """The target's compliance profile; refuses a pose target too far outside the workspace box
        and an unknown profile."""
        if msg.translation_mode == POSE:
            lower, upper = self.box
            outside = np.maximum(lower - msg.position, np.asarray(msg.position) - upper).max()
            if outside > self.params.refuse_outside_m:
                raise ValueError(f"pose target {np.round(msg.position, 3).tolist()} is {outside:.3f} m outside "
                                 f"the workspace box")
        return find_profile(msg.compliance_profile or self.params.default_profile)


class StandbyServo(Servo):
    """The same servo, waiting beside the active one to take the arm when its commands stop."""

    name = "servo_standby"
    Params = StandbyServoParams


@dataclass(frozen=True)
class _Step:
    """A step's state and what it started from, to do it again with a newer target."""

    state: msgs.wam_state_t
    now: int
    dt: float
    q_ref: np.ndarray | None
    qd_command: np.ndarray | None
    acceleration: np.ndarray | None
    yielded_us: int
    goal_position: np.ndarray | None
    goal_rotation: np.ndarray | None
    stall: StallDetector
