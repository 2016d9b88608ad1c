"""The assist service: one SERVO_TARGET and one ASSIST_STATUS per USER_COMMAND.

It answers each command as it arrives, so the chain's latency is the decoder's bins and the
servo's tick, never a timer of its own; a silent user means silent targets, and the servo's
deadman stops the arm. In both modes the user commands 4 DoF and the wrist orientation is the
computer's: held at the named pose's (direct control), or blended toward the grasp's (AIT).
Stale, empty or missing OBJECTS give no assistance: alpha is 1 and the command goes through as in
direct control.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.robot.description import load_description
from ait.robot.grip import holds
from ait.robot.kinematics import grasp_pose
from ait.runtime import Input, ParamError, Service, param
from services.assist.arbitration import BreakAwayParams
from services.assist.autonomy import Autonomy, AutonomyParams, Decision, SeenObject
from services.assist.direct import Wrist, direct_status, direct_target
from services.assist.hand_assist import HandAssistParams
from services.assist.steady import SteadyObjects

MODES = ("dc", "ait")
Target = msgs.servo_target_t


@dataclass(frozen=True)
class AssistParams:
    mode: str = param("dc", "dc: the user's velocities as they are; ait: autonomy infused teleoperation")
    wrist_pose: str = param("neutral", "named arm pose of the robot description whose wrist orientation is held")
    max_angular_speed: float = param(0.5, "rad/s, speed cap of the wrist's turn to its held or blended orientation")
    compliance_profile: str = param("free", "model-library compliance profile sent to the servo away from objects")
    grasp_profile: str = param("grasp", "compliance profile inside an envelope and while holding")
    # AIT
    alpha_min: float = param(0.2, "the user's least share of control (per user)")
    arbitration_slope: float = param(6.0, "a of alpha = 1 / (1 + exp(-a (1 - I) + o))")
    cost_per_m: float = param(10.0, "beta of the max-entropy trajectory cost, per m")
    grasp_cost_threshold: float = param(2.0, "grasps costlier than this (k_t t / (k_r c_rot)) are not offered")
    assist_speed: float = param(0.15, "m/s, speed cap of the blended motion toward D")
    user_lookahead_s: float = param(0.25, "U = E + v_u x this; the inverse of the servo's pose gain")
    objects_timeout_s: float = param(1.0, "OBJECTS older than this count as none")
    steady_reports: int = param(10, "a still object's last reports averaged for its grasp poses (1: none)")
    moved_m: float = param(0.03, "a report this far from an object's average starts the average again")
    contact_n: float = param(1.0, "a finger touches the object when its pad presses this hard")
    grip_fingers: int = param(2, "the hand holds an object when this many fingers touch it")
    stall_rad_s: float = param(0.3, "rad/s, a touching finger grips once its inner link closes slower than this")
    close_distance_m: float = param(0.02, "the user's close is let through once the hand is this close to the grasp")
    release_threshold: float = param(0.4, "low-passed open signal that releases a held object")
    release_time_constant_s: float = param(0.3, "time constant of the release signal's low-pass")
    open_rad: float = param(0.3, "rad, after a release the hand is open when every inner link is below this")
    release_area_lower_m: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0), "lower corner of the world box above the release area (equal corners: none)")
    release_area_upper_m: tuple[float, float, float] = param((0.0, 0.0, 0.0), "its upper corner")
    breakaway_hold_s: float = param(0.5, "s of disagreement with the assistance that give the user control")
    breakaway_rejoin_s: float = param(1.0, "s of agreement that give it back")


class Assist(Service):
    """Turns USER_COMMAND into SERVO_TARGET and reports what it does in ASSIST_STATUS."""

    name = "assist"
    Params = AssistParams
    inputs = (
        Input("USER_COMMAND", "on_command"),
        Input("WAM_STATE", "on_wam_state"),
        Input("HAND_STATE", "on_hand_state"),
        Input("OBJECTS", "on_objects"),
    )
    outputs = ("SERVO_TARGET", "ASSIST_STATUS")

    def start(self, now: int) -> None:
        p = self.params
        if p.mode not in MODES:
            raise ParamError(f"assist: mode {p.mode!r} is not one of {', '.join(MODES)}")
        for name in ("max_angular_speed", "assist_speed", "user_lookahead_s", "cost_per_m", "moved_m"):
            if getattr(p, name) <= 0:
                raise ParamError(f"assist: {name} must be positive, not {getattr(p, name)}")
        if any(low > high for low, high in zip(p.release_area_lower_m, p.release_area_upper_m)):
            raise ParamError(f"assist: release_area_lower_m {p.release_area_lower_m} is above its upper corner")
        if p.steady_reports < 1:
            raise ParamError(f"assist: steady_reports must be at least 1, not {p.steady_reports}")
        if not 0.0 < p.alpha_min < 1.0:
            raise ParamError(f"assist: alpha_min must be in (0, 1), not {p.alpha_min}")
        self.description = load_description()
        poses = self.description.arm.poses_rad
        if p.wrist_pose not in poses:
            raise ParamError(f"assist: wrist_pose {p.wrist_pose!r} is not one of {', '.join(poses)}")
        orientation = Rotation.from_matrix(grasp_pose(self.description, poses[p.wrist_pose])[:3, :3]).as_quat()
        self.wrist = Wrist(tuple(float(v) for v in orientation), p.max_angular_speed)
        limits = self.description.arm.position_limits_rad
        self.autonomy = Autonomy(_autonomy_params(p), self.description, orientation, limits[:, 0], limits[:, 1])
        self.q: np.ndarray | None = None
        self.hand_state: msgs.hand_state_t | None = None
        self.hand_at_command: msgs.hand_state_t | None = None  # at the last command: is the hand still closing?
        self.objects: list[SeenObject] | None = None
        self.steady = SteadyObjects(p.steady_reports, p.moved_m)
        self.objects_us = 0
        self.last_command_us: int | None = None
        self.ctx.metrics.update(commands=0, assisted=0)

    def on_wam_state(self, msg: msgs.wam_state_t, now: int) -> None:
        self.q = np.array(msg.position)

    def on_hand_state(self, msg: msgs.hand_state_t, now: int) -> None:
        self.hand_state = msg

    def on_objects(self, msg: msgs.objects_t, now: int) -> None:
        self.objects_us = now
        self.objects = None if msg.stale else self.steady.update([
            SeenObject(o.track_id, o.type, np.array(o.position), np.array(o.orientation)) for o in msg.objects])

    def on_command(self, msg: msgs.user_command_t, now: int) -> None:
        self.ctx.metrics["commands"] += 1
        dt = 0.0 if self.last_command_us is None else (now - self.last_command_us) / 1e6
        self.last_command_us = now
        if self.params.mode == "dc" or self.q is None:  # AIT without the arm's state: nothing to assist from
            self.ctx.publish("SERVO_TARGET", direct_target(msg, self.wrist, self.params.compliance_profile, now))
            self.ctx.publish("ASSIST_STATUS", direct_status(msg, now))
            return
        holding, self.hand_at_command = self._holding(), self.hand_state
        inner = None if self.hand_state is None else tuple(self.hand_state.inner)
        decision = self.autonomy.decide(grasp_pose(self.description, self.q), self.q, np.array(msg.velocity),
                                        msg.grasp_velocity, self._fresh_objects(now), holding,
                                        self._hand_open(), dt, inner)
        self.ctx.metrics["assisted"] += decision.position_m is not None
        self.ctx.publish("SERVO_TARGET", self._target(msg, decision, now))
        self.ctx.publish("ASSIST_STATUS", _status(msg, decision, now))

    def _fresh_objects(self, now: int) -> list[SeenObject] | None:
        if now - self.objects_us > self.params.objects_timeout_s * 1e6:
            return None
        return self.objects

    def _holding(self) -> bool:
        hand, p = self.hand_state, self.params
        squeezing = self.autonomy.hand.state == msgs.assist_status_t.HAND_SQUEEZE
        return hand is not None and holds(hand, self.hand_at_command, squeezing, p.contact_n, p.stall_rad_s,
                                          p.grip_fingers)

    def _hand_open(self) -> bool:
        hand = self.hand_state
        return hand is None or max(hand.inner) < self.params.open_rad

    def _target(self, command: msgs.user_command_t, decision: Decision, now: int) -> Target:
        p = self.params
        gripping = decision.in_envelope or decision.hand.state == msgs.assist_status_t.HAND_SQUEEZE
        target = direct_target(command, self.wrist, p.grasp_profile if gripping else p.compliance_profile, now)
        if decision.position_m is not None:
            target.translation_mode = Target.TARGET_POSE
            target.position = decision.position_m.tolist()
            target.orientation = decision.orientation_xyzw.tolist()
            target.linear_velocity = [0.0, 0.0, 0.0]  # the user's share is in D already
            target.max_linear_speed = p.assist_speed
        hand = decision.hand
        target.hand_mode, target.hand_velocity = hand.mode, hand.velocity
        target.hand_preset, target.squeeze = list(hand.preset), hand.squeeze
        target.hand_finger_still = list(hand.still)
        return target


def _autonomy_params(p: AssistParams) -> AutonomyParams:
    area = (p.release_area_lower_m, p.release_area_upper_m)
    return AutonomyParams(
        release_area_m=None if area[0] == area[1] else area,
        cost_per_m=p.cost_per_m, cost_threshold=p.grasp_cost_threshold, slope=p.arbitration_slope,
        alpha_min=p.alpha_min, user_lookahead_s=p.user_lookahead_s,
        breakaway=BreakAwayParams(hold_s=p.breakaway_hold_s, rejoin_s=p.breakaway_rejoin_s),
        hand=HandAssistParams(close_distance_m=p.close_distance_m, release_threshold=p.release_threshold,
                              release_time_constant_s=p.release_time_constant_s))


def _status(command: msgs.user_command_t, decision: Decision, now: int) -> msgs.assist_status_t:
    status = direct_status(command, now)
    status.mode = msgs.assist_status_t.MODE_AIT
    status.goal_track_id, status.goal_probability = decision.goal_track_ids, decision.goal_probabilities
    status.num_goals = len(decision.goal_track_ids)
    status.chosen_track_id, status.chosen_grasp = decision.chosen_track_id, decision.chosen_grasp
    status.in_envelope, status.progress = decision.in_envelope, decision.progress
    status.confidence, status.alpha = 1.0 - decision.progress, decision.alpha
    status.breakaway, status.hand_assist = decision.breakaway, decision.hand.state
    return status
