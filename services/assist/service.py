"""The assist service: one SERVO_TARGET and one ASSIST_STATUS per USER_COMMAND.

It answers each command as it arrives, so the chain's latency is the decoder's bins and the
servo's tick, never a timer of its own; a silent user means silent targets, and the servo's
deadman stops the arm. In both modes the user commands 4 DoF and the wrist orientation is the
computer's: held at the named pose's (direct control), or blended toward the grasp's (AIT).
Stale, empty or missing OBJECTS give no assistance: alpha is 1 and the command goes through as in
direct control.
"""

import numpy as np
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.direct_control import Wrist, direct_status, direct_target
from ait.robot.description import load_description
from ait.robot.grip import holds
from ait.robot.kinematics import grasp_pose
from ait.runtime import Input, ParamError, Service
from services.assist.autonomy import Autonomy, Decision, SeenObject
from services.assist.params import AssistParams
from services.assist.steady import SteadyObjects

Target = msgs.servo_target_t


class Assist(Service):
    """Turns USER_COMMAND into SERVO_TARGET and reports what it does in ASSIST_STATUS."""

    name = "assist"
    Params = AssistParams
    inputs = (
        Input("USER_COMMAND", "on_command"),
        Input("ARM_STATE", "on_arm_state"),
        Input("HAND_STATE", "on_hand_state"),
        Input("OBJECTS", "on_objects"),
    )
    outputs = ("SERVO_TARGET", "ASSIST_STATUS")
    realtime_priority = 50  # as the decoder's: the next hop of the user's commands

    def start(self, now: int) -> None:
        p = self.params
        self.description = load_description()
        poses = self.description.arm.poses_rad
        if p.wrist_pose not in poses:
            raise ParamError(f"{p.wrist_pose!r} is not one of {', '.join(poses)}", "assist.wrist_pose")
        orientation = Rotation.from_matrix(grasp_pose(self.description, poses[p.wrist_pose])[:3, :3]).as_quat()
        self.wrist = Wrist(tuple(float(v) for v in orientation), p.max_angular_speed)
        limits = self.description.arm.position_limits_rad
        self.autonomy = Autonomy(p, self.description, orientation, limits[:, 0], limits[:, 1])
        self.q: np.ndarray | None = None
        self.hand_state: msgs.hand_state_t | None = None
        self.hand_at_command: msgs.hand_state_t | None = None  # at the last command: is the hand still closing?
        self.objects: list[SeenObject] | None = None
        self.steady = SteadyObjects(p.steady_reports, p.moved_m)
        self.objects_us = 0
        self.last_command_us: int | None = None
        self.ctx.metrics.update(commands=0, assisted=0)

    def on_arm_state(self, msg: msgs.wam_state_t, now: int) -> None:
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
        self.autonomy.check_reach()  # with the target out: the next command is 20-30 ms away

    def _fresh_objects(self, now: int) -> list[SeenObject] | None:
        if now - self.objects_us > self.params.objects_timeout_s * 1e6:
            return None
        return self.objects

    def _holding(self) -> bool:
        hand, p = self.hand_state, self.params.hand
        squeezing = self.autonomy.hand.state == msgs.assist_status_t.HAND_SQUEEZE
        return hand is not None and holds(hand, self.hand_at_command, squeezing, p.contact_n, p.stall_rad_s,
                                          p.grip_fingers)

    def _hand_open(self) -> bool:
        hand = self.hand_state
        return hand is None or max(hand.inner) < self.params.hand.open_rad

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
