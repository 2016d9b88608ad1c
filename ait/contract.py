"""The channel contract: every channel of the rig, its message type, nominal rate and meaning.

The one place that says which type travels on which channel. Services name channels; the runtime
looks the type up here, decodes with it and validates with ``ait.validation``. Units, frames and
quaternion order are written in each type's ``.lcm`` file under ``messages/``.
"""

from dataclasses import dataclass

from ait import msgs

# WAM_STATE's safety states in which the arm is faulted (its motors shorted), with a word for each
ARM_FAULTS = {msgs.wam_state_t.SAFETY_FAULT_VELOCITY: "velocity", msgs.wam_state_t.SAFETY_FAULT_TIMEOUT: "watchdog",
              msgs.wam_state_t.SAFETY_FAULT_TORQUE: "torque"}


@dataclass(frozen=True)
class Channel:
    name: str
    type: type
    rate_hz: float | None  # the rate it is published at (the BCI chain's: subject 2's bins); None: on demand
    doc: str
    simulation_only: bool = False
    # its utime is the publisher's clock when it was sent (a real-time receiver refuses one far from
    # its own clock: ait.runtime.host); False for an instruction sent again with the utime it had
    fresh_utime: bool = True
    # a hardware stream or the arm's commands: a receiver takes it from one publisher at a time, and
    # from another only once the one it had has been silent this long (s; a restarted or standby
    # publisher); meanwhile the other's are refused as "second publisher". None: any publisher
    one_publisher_s: float | None = None


def _channels(*channels: Channel) -> dict[str, Channel]:
    return {c.name: c for c in channels}


CHANNELS: dict[str, Channel] = _channels(
    Channel("WAM_STATE", msgs.wam_state_t, 500.0, "joint positions, velocities, torques, safety state",
            one_publisher_s=0.05),
    Channel("WAM_COMMAND", msgs.wam_command_t, 550.0,
            "joint torques (the WAM is torque-controlled): one per WAM_STATE and one per SERVO_TARGET",
            one_publisher_s=0.01),  # within the standby servo's 20 ms before it takes over
    Channel("ARM_STATE", msgs.wam_state_t, 50.0, "WAM_STATE at 50 Hz, for the services that do not servo the arm"),
    Channel("WAM_FT", msgs.wam_ft_t, 500.0, "wrist force and torque, sensor frame", one_publisher_s=0.05),
    Channel("HAND_STATE", msgs.hand_state_t, 50.0, "spread, inner/outer finger angles, breakaway, pad forces",
            one_publisher_s=0.05),
    Channel("HAND_COMMAND", msgs.hand_command_t, 50.0, "per-motor velocity or position command",
            one_publisher_s=0.05),
    Channel("CAMERA_RGBD", msgs.camera_rgbd_t, 10.0, "RGB-D frame with intrinsics and camera pose"),
    Channel("NEURAL_BINS", msgs.neural_bins_t, 50.0, "threshold crossings per channel, 20 or 30 ms bins (50 or 33 Hz)"),
    Channel("USER_COMMAND", msgs.user_command_t, 50.0, "end-effector and grasp velocity, one per bin (50 or 33 Hz)"),
    Channel("OBJECTS", msgs.objects_t, 10.0, "tracked objects: type, pose, score, track id; one per camera frame"),
    Channel("SERVO_TARGET", msgs.servo_target_t, 50.0, "desired end-effector motion, hand command, compliance",
            one_publisher_s=0.1),  # the servo's deadman
    Channel("ASSIST_STATUS", msgs.assist_status_t, 50.0, "goal probabilities, grasp, progress, alpha, mode"),
    Channel("SIM_TRUTH", msgs.sim_truth_t, 50.0, "ground-truth object poses and contacts", simulation_only=True),
    Channel("SIM_CONTROL", msgs.sim_control_t, None, "reset, spawn, remove or place objects", simulation_only=True),
    Channel("SIM_EVENT", msgs.sim_event_t, None, "answer to each SIM_CONTROL request", simulation_only=True),
    Channel("TASK", msgs.task_t, None, "the experimenter's instruction to the subject, sent again unchanged",
            fresh_utime=False),
    Channel("TRIAL_EVENT", msgs.trial_event_t, None, "trial start, grasp, drop, transfer, success, timeout"),
    Channel("HEARTBEAT", msgs.heartbeat_t, 1.0, "liveness, rates, lateness, rejects of every service"),
    Channel("OPERATOR", msgs.operator_command_t, None, "a person's requests to the rig: reset the arm's fault"),
)


def channel(name: str) -> Channel:
    try:
        return CHANNELS[name]
    except KeyError:
        raise KeyError(f"channel {name!r} is not in the contract (ait/contract.py)") from None
