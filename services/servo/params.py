"""The servo's parameters: one frozen dataclass, units in the names, overridable from a rig config."""

from dataclasses import dataclass

from ait.runtime import ParamError, param

MAX_TAKEOVER_S = 0.04  # the arm's watchdog is 50 ms
Joints = tuple[float, float, float, float, float, float, float]


@dataclass(frozen=True)
class ServoParams:
    # task space
    translation_weight: float = param(1.0, "weight of the translation error in the least squares (per m^2)")
    rotation_weight_m2: float = param(0.04, "weight of the rotation error: 1 rad counts as this many m^2")
    damping_m2: float = param(1e-3, "damped least squares lambda: trades tracking for bounded joint speeds")
    pose_gain_per_s: float = param(4.0, "proportional gain from pose error to twist")
    leash_m: float = param(0.01, "a velocity-integrated goal stays this close to the reference position")
    leash_rad: float = param(0.03, "and this close to the reference orientation")
    # nullspace
    neutral_gain_per_s: float = param(0.3, "nullspace pull toward the neutral pose (good manipulability)")
    elbow_margin_m: float = param(0.15, "the elbow is pushed up when lower than this above the table")
    elbow_gain_per_m_s: float = param(20.0, "nullspace speed per m^2 of elbow-height deficit (hinge gradient)")
    table_height_m: float = param(0.0, "the table top, world z")
    # limits
    workspace_lower_m: tuple[float, float, float] = param(
        (0.2, -0.7, 0.03), "grasp-frame box, world, lower corner (the palm 7.5 cm above the table at its floor)")
    workspace_upper_m: tuple[float, float, float] = param((0.85, 0.4, 0.8), "grasp-frame box, world, upper corner")
    workspace_decel_m_s2: float = param(1.0, "braking at the box faces: approach speed <= sqrt(2 a d)")
    workspace_return_per_s: float = param(5.0, "speed back into the box per m outside it")
    workspace_tolerance_m: float = param(0.002, "the last guard keeps the reference within this of the box "
                                                "(the joint limits can turn the hand's motion)")
    refuse_outside_m: float = param(0.05, "a pose target farther than this outside the box is refused")
    joint_margin_rad: float = param(0.08, "the reference stops this far inside the joint position limits")
    velocity_fractions: Joints = param((0.8, 0.8, 0.8, 0.8, 0.5, 0.5, 0.5),
                                       "joint speeds stay below these shares of the hardware limits (the "
                                       "wrist's light links overshoot their reference most)")
    acceleration_limits_rad_s2: Joints = param((2.0, 2.0, 4.0, 4.0, 8.0, 8.0, 8.0), "joint acceleration limits")
    # joint control
    velocity_gains_n_m_s: Joints = param((25.0, 40.0, 10.0, 12.0, 0.25, 1.5, 0.15),
                                         "P of the joint-velocity loop (J5 + J7 below inertia / period of "
                                         "their light mode, 0.69; J6 carries the hand, 10)")
    integral_gains_n_m: Joints = param((150.0, 300.0, 60.0, 100.0, 3.0, 10.0, 1.0),
                                       "I of the joint-velocity loop (N m per rad of reference lead)")
    feedforward_time_constant_s: float = param(0.005, "the reference's acceleration, fed forward as M(q) times it, "
                                                     "is smoothed over this: a step in acceleration (a new "
                                                     "command, a takeover) is not a step in torque")
    # compliance and stall
    compliance_gain_rad_s_per_n_m: float = param(
        0.05, "K: reference yield speed per N m of J^T F_e (x the profile's gain_scale)")
    default_profile: str = param("free", "compliance profile when a target names none")
    stall_fraction: float = param(0.6, "a joint stalls when its integral torque passes this share of its PID limit")
    stall_ramp_s: float = param(0.5, "a stalled joint's controller torque ramps down (and back up) over this time")
    stall_release_rad_s: float = param(0.02, "a stalled joint recovers once commanded this fast away from the stall")
    # payload
    grip_contact_n: float = param(1.0, "a finger touches the held object when its pad presses this hard")
    grip_fingers: int = param(2, "the hand holds an object when this many fingers touch it")
    max_payload_kg: float = param(2.0, "the payload read while holding is capped at this")
    payload_time_constant_s: float = param(0.25, "the weight read while holding is smoothed over this")
    # deadman
    deadman_timeout_s: float = param(0.1, "stop when no valid target came for this long (3 bins at 33 Hz, as "
                                           "MoveIt Servo's incoming_command_timeout)")
    deadman_slowdown_s: float = param(0.045, "a target older than this (a bin late at 33 Hz) is followed ever "
                                             "slower, down to the stop at deadman_timeout_s: a dead upstream's "
                                             "braking starts sooner, one lost target costs a little speed")
    # faults
    clear_watchdog_faults: bool = param(False, "clear a watchdog fault (no WAM_COMMAND in time: this servo "
                                               "restarted, or its host stalled) and take the arm back from "
                                               "where it is; a velocity or torque fault is left to the operator. "
                                               "A rig's policy: the simulated rig sets it")
    # standby
    standby: bool = param(False, "a standby servo: it takes the arm only when the active servo's commands stop "
                                 "reaching it, and steps back for another servo's (services/servo/role.py)")
    takeover_after_s: float = param(0.02, "a servo not commanding takes the arm once the applied command is "
                                          "this old (well within the arm's 50 ms watchdog)")

    def __post_init__(self):
        if not 0.0 < self.takeover_after_s <= MAX_TAKEOVER_S:
            raise ParamError(f"must be within (0, {MAX_TAKEOVER_S}] s, so that the arm's watchdog does not fault "
                             f"first, not {self.takeover_after_s}", "takeover_after_s")
        if not self.feedforward_time_constant_s > 0.0:
            raise ParamError(f"must be above 0 s, not {self.feedforward_time_constant_s}",
                             "feedforward_time_constant_s")
        if not 0.0 < self.deadman_slowdown_s <= self.deadman_timeout_s:
            raise ParamError(f"must be within (0, deadman_timeout_s = {self.deadman_timeout_s}] s, not "
                             f"{self.deadman_slowdown_s}", "deadman_slowdown_s")
        if not 0.0 <= self.workspace_tolerance_m <= 0.05:
            raise ParamError(f"must be within [0, 0.05] m, not {self.workspace_tolerance_m}", "workspace_tolerance_m")


@dataclass(frozen=True)
class StandbyServoParams(ServoParams):
    standby: bool = param(True, "the rig's standby servo: it takes the arm only when the active servo's commands "
                                "stop reaching it")
