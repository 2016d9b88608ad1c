"""The simulated BCI subject: instructed by TASK, watching the rig, firing NEURAL_BINS.

It sees the arm (WAM_STATE through the forward kinematics of the grasp frame), the hand
(HAND_STATE) and the objects (SIM_TRUTH) a visual delay late, with the hand's depth along its line
of sight misjudged (:mod:`.sight`), goes through the phases of the instruction on that view
(:mod:`.phases`), intends a velocity with a human-like feedback law and
motor noise (:mod:`.control`), and that intention drives the implant's population of channels
(:mod:`ait.bci.population`), one bin of threshold crossings per bin period. Under WATCH it intends
the motion it sees, with the engagement of observation (two-step calibration, step 1).

The implant is the profile's; ``session_seed`` picks the recording day, so a decoder calibrated
with the same seed (``scripts/make_decoder.py --seed``) fits, and another day's drift shows as it
would. The bins' own randomness comes from the runtime's seeded generator.
"""

import functools
from dataclasses import dataclass

import numpy as np

from ait import msgs
from ait.bci.population import PROFILES, Population, session, threshold_crossings
from ait.model_library import ModelLibraryError, load_object
from ait.model_library.geometry import bounding_box
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose, jacobian
from ait.runtime import Input, ParamError, Periodic, Service, param
from services.subject.control import ControlLaw, MotorNoise, intended_velocity
from services.subject.delay import DelayLine
from services.subject.phases import (
    Action,
    Phase,
    Plan,
    Seen,
    SeenObject,
    Task,
    first_state,
    goal_of,
    hand_aperture,
    next_state,
)
from services.subject.sight import Stillness, misjudged

PROFILE_BY_NAME = {profile.name: profile for profile in PROFILES}
PHASES = list(Phase)
INT16_MAX = np.iinfo(np.int16).max


@functools.cache
def aim_height_m(type_name: str) -> float:
    """How far above an object's origin the subject holds the hand to grasp it from the top, the way
    a user's own close shuts every finger: the height of the library's grasp from above that closes
    them all; for an object only pinched from above, its top (the assistance's pinch is no way the
    user's own hand closes); 0 for a type the library does not have, or one without a grasp from above."""
    try:
        model = load_object(type_name)
    except ModelLibraryError:
        return 0.0
    from_above = [g for g in model.grasps if g.approach[2] < -0.9]
    whole_hand = [g.position_m[2] for g in from_above if not g.pinch]
    if whole_hand:
        return max(whole_hand)
    return float(bounding_box(model)[1][2]) if from_above else 0.0


@dataclass(frozen=True)
class SubjectParams:
    profile: str = param("subject_1", f"the implant and its bins: {', '.join(PROFILE_BY_NAME)}")
    session_seed: int = param(0, "the recording day; the calibration's seed (make_decoder.py --seed) "
                                 "is the day the decoder was fitted on")
    visual_delay_s: float = param(0.2, "how old the subject's view of the arm, hand and objects is")
    seat_m: tuple[float, float, float] = param((0.5, 1.0, 0.45), "the subject's eyes, world: about 1 m to the "
                                                                  "robot's left, seated above the table")
    depth_error_m: float = param(0.02, "std of the hand's misjudged depth along the line of sight, drawn "
                                       "at each reach")
    max_depth_error_m: float = param(0.025, "misjudgments stop here: a gap wider than this is seen for what "
                                            "it is (below the 3 cm at which the subject starts closing)")
    still_radius_m: float = param(0.01, "the seen hand stays put while it keeps within this of where it stopped")
    gain_per_s: float = param(2.5, "intended speed per m from the goal (m/s per m)")
    max_speed_m_s: float = param(0.15, "the intended speed's ceiling")
    damping: float = param(0.3, "share of the seen velocity intended against it (braking)")
    grasp_gain: float = param(4.0, "grasp velocity per unit of aperture error (aperture 0 open .. 1 closed)")
    signal_noise: float = param(0.3, "signal-dependent noise: std per axis as a share of |u| (normalised)")
    slow_noise: float = param(0.25, "slow noise of aim and timing: std, normalised units (0.15 m/s = 1)")
    slow_noise_time_constant_s: float = param(0.5, "how slowly the aim wanders")
    observation_engagement: float = param(0.5, "WATCH: modulation while watching, as a share of controlling")

    def __post_init__(self):
        if self.profile not in PROFILE_BY_NAME:
            raise ParamError(f"{self.profile!r} is not one of {', '.join(PROFILE_BY_NAME)}", "profile")
        for name in ("visual_delay_s", "depth_error_m", "max_depth_error_m"):
            if not getattr(self, name) >= 0:
                raise ParamError(f"must be >= 0, not {getattr(self, name)}", name)

    @property
    def bin_hz(self) -> float:
        """The profile's bins per second (33.3 Hz subject_1, 50 Hz subject_2), a whole period in us."""
        return 1e6 / round(PROFILE_BY_NAME[self.profile].bin_s * 1e6)


@dataclass(frozen=True)
class ArmView:
    position_rad: np.ndarray
    velocity_rad_s: np.ndarray


class Subject(Service):
    """A simulated BCI user: TASK and the delayed view of the rig in, NEURAL_BINS out."""

    name = "subject"
    Params = SubjectParams
    inputs = (
        Input("TASK", "on_task"),
        Input("SIM_TRUTH", "on_truth"),
        Input("WAM_STATE", "on_wam_state"),
        Input("HAND_STATE", "on_hand_state"),
    )
    outputs = ("NEURAL_BINS",)
    periodic = (Periodic("emit_bin", hz="bin_hz"),)

    def start(self, now: int) -> None:
        p = self.params
        self.profile = PROFILE_BY_NAME[p.profile]
        self.bin_us = round(1e6 / p.bin_hz)
        implant = Population.from_profile(self.profile, np.random.default_rng(self.profile.seed))
        self.population = session(implant, np.random.default_rng(p.session_seed))
        self.description = load_description()
        inner = self.description.hand.inner
        self.inner_max_rad = inner.upper_rad
        self.full_close_s = inner.upper_rad / inner.velocity_rad_s  # grasp velocity 1 closes in this
        rest_m = grasp_pose(self.description, self.description.arm.poses_rad["neutral"])[:3, 3]
        self.plan = Plan(rest_m=tuple(float(v) for v in rest_m))
        self.law = ControlLaw(p.gain_per_s, p.max_speed_m_s, p.damping, p.grasp_gain)
        self.noise = MotorNoise(p.signal_noise, p.slow_noise, p.slow_noise_time_constant_s, self.profile.bin_s,
                                self.ctx.rng)
        self.delay_us = round(p.visual_delay_s * 1e6)
        keep_us = self.delay_us + 2 * self.bin_us  # WATCH compares two views a bin apart
        self.arm, self.hand, self.truth = DelayLine(keep_us), DelayLine(keep_us), DelayLine(keep_us)
        self.task = Task(Action.REST)
        self.instruction: tuple | None = None  # the TASK acted on, to know its repeats
        self.state = first_state(self.task)
        self.depth_error_m = 0.0  # this attempt's misjudgment of the hand's depth
        self.stillness = Stillness(p.still_radius_m)
        self.bin_index = 0
        self.ctx.metrics.update(bins=0, phase=0, step_ms=0.0, depth_error_m=0.0)
        self.ctx.log.info("subject: %s (%d channels, %g ms bins), session %d", self.profile.name,
                          self.profile.n_channels, self.bin_us / 1e3, p.session_seed)

    # --- what it hears and sees --------------------------------------------------------------------

    def on_task(self, msg: msgs.task_t, now: int) -> None:
        instruction = (msg.utime, msg.trial_id, msg.action, msg.object, tuple(msg.destination), msg.lift_height)
        if instruction == self.instruction:  # repeated for whoever missed it: already under way
            return
        self.instruction = instruction
        self.task = Task(Action(msg.action), msg.object, np.array(msg.destination), msg.lift_height)
        self.state = first_state(self.task)
        self._judge_depth()
        self.ctx.log.info("subject: trial %d, %s %s", msg.trial_id, self.task.action.name, msg.object)

    def on_wam_state(self, msg: msgs.wam_state_t, now: int) -> None:
        self.arm.push(msg.utime, ArmView(np.array(msg.position), np.array(msg.velocity)))

    def on_hand_state(self, msg: msgs.hand_state_t, now: int) -> None:
        self.hand.push(msg.utime, hand_aperture(msg.inner, self.inner_max_rad))

    def on_truth(self, msg: msgs.sim_truth_t, now: int) -> None:
        self.truth.push(msg.utime, {o.name: SeenObject(np.array(o.position), o.touching_hand, aim_height_m(o.type))
                                    for o in msg.objects})

    # --- one bin ---------------------------------------------------------------------------------------

    def emit_bin(self, now: int, dt: float) -> None:
        clock = self.ctx.perf_counter
        started = clock()
        counts = threshold_crossings(self.population, self._intention(now), self.profile.bin_s, self.ctx.rng)
        self.ctx.publish("NEURAL_BINS", self._bins(now, counts))
        self.bin_index += 1
        self.ctx.metrics.update(bins=self.bin_index, phase=PHASES.index(self.state.phase),
                                step_ms=1e3 * (clock() - started), depth_error_m=self.depth_error_m)

    def _intention(self, now: int) -> np.ndarray:
        """This bin's intended 4-D velocity; at rest, or before the first view of the arm, none."""
        seen_at = now - self.delay_us
        arm = self.arm.at(seen_at)
        if self.state.phase == Phase.REST or arm is None:
            return np.zeros(4)
        velocity_m_s = jacobian(self.description, arm.position_rad)[:3] @ arm.velocity_rad_s
        aperture = self.hand.at(seen_at) or 0.0
        if self.state.phase == Phase.WATCH:
            before = self.hand.at(seen_at - self.bin_us)
            grasp = 0.0 if before is None else (aperture - before) / self.profile.bin_s * self.full_close_s
            return self.noise(self.params.observation_engagement * np.append(velocity_m_s, grasp))
        hand_m = misjudged(grasp_pose(self.description, arm.position_rad)[:3, 3], self.params.seat_m,
                           self.depth_error_m)
        seen = Seen(hand_m, aperture, self.truth.at(seen_at) or {}, self.stillness.update(hand_m, seen_at / 1e6))
        was = self.state.phase
        self.state = next_state(self.state, self.task, seen, self.plan)
        if self.state.phase == Phase.REACH and was != Phase.REACH:
            self._judge_depth()
        goal = goal_of(self.state, self.task, seen, self.plan)
        return self.noise(intended_velocity(self.law, goal.position_m, goal.aperture, hand_m, velocity_m_s, aperture))

    def _judge_depth(self) -> None:
        """A new attempt (an instruction, or a reach again): the hand's depth is misjudged afresh."""
        p = self.params
        self.depth_error_m = float(np.clip(p.depth_error_m * self.ctx.rng.standard_normal(), -p.max_depth_error_m,
                                           p.max_depth_error_m))

    def _bins(self, now: int, counts: np.ndarray) -> msgs.neural_bins_t:
        msg = msgs.neural_bins_t()
        msg.utime, msg.bin_index = now, self.bin_index
        msg.bin_start_utime, msg.bin_width_us = now - self.bin_us, self.bin_us
        msg.num_channels = counts.size
        msg.counts = np.minimum(counts, INT16_MAX).astype("<i2").tobytes()
        msg.counts_size = len(msg.counts)
        return msg
