"""The subject service in lockstep: its bins, their reproducibility, and what they carry."""

import numpy as np
import pytest

from ait import msgs
from ait.bci.population import SUBJECT_1, SUBJECT_2, rates_hz
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose, jacobian
from ait.runtime import Lockstep, ParamError
from services.decoder import Decoder
from services.decoder.service import DecoderParams
from services.subject import Subject
from services.subject.service import SubjectParams, aim_height_m
from tests.services.subject.conftest import CALIBRATION_SEED, NEUTRAL_RAD, StillArm

DESCRIPTION = load_description()
HAND_M = grasp_pose(DESCRIPTION, NEUTRAL_RAD)[:3, 3]


def collect(sim: Lockstep, channel: str, msg_type) -> list:
    received = []
    sim.tap(channel, lambda _channel, data, now: received.append(msg_type.decode(data)))
    return received


def task(action: int, destination=(0.0, 0.0, 0.0)) -> msgs.task_t:
    msg = msgs.task_t()
    msg.action, msg.destination = action, list(destination)
    return msg


def counts(msg: msgs.neural_bins_t) -> np.ndarray:
    return np.frombuffer(msg.counts, dtype="<i2")


@pytest.mark.parametrize("profile", [SUBJECT_1, SUBJECT_2], ids=lambda p: p.name)
def test_one_bin_per_bin_period_with_every_channel_and_consecutive_indices(profile):
    with Lockstep(seed=1) as sim:
        sim.add(Subject, SubjectParams(profile=profile.name))
        bins = collect(sim, "NEURAL_BINS", msgs.neural_bins_t)
        sim.run_for(3.0)
    width_us = round(profile.bin_s * 1e6)
    assert len(bins) == round(3.0 / profile.bin_s)
    assert [b.bin_index for b in bins] == list(range(len(bins)))
    assert {b.bin_width_us for b in bins} == {width_us}
    assert all(b.bin_start_utime == b.utime - width_us for b in bins)
    assert np.all(np.diff([b.utime for b in bins]) == width_us)
    assert {(b.num_channels, b.counts_size) for b in bins} == {(profile.n_channels, 2 * profile.n_channels)}


def reaching_bytes(seed: int, again: msgs.task_t | None = None) -> list[bytes]:
    """The bins of a 2 s reach; ``again``: a TASK sent 1 s into it."""
    with Lockstep(seed=seed) as sim:
        sim.add(StillArm)
        sim.add(Subject, SubjectParams(session_seed=CALIBRATION_SEED))
        bins = []
        sim.tap("NEURAL_BINS", lambda _channel, data, now: bins.append(data))
        sim.publish("TASK", task(msgs.task_t.ACTION_REACH, HAND_M + [0.1, 0.0, 0.0]))
        sim.run_for(1.0)
        if again is not None:
            sim.publish("TASK", again)
        sim.run_for(1.0)
    return bins


def test_the_same_seed_gives_the_same_bins_bit_for_bit():
    first = reaching_bytes(seed=7)
    assert len(first) == 67 and reaching_bytes(seed=7) == first
    assert reaching_bytes(seed=8) != first


def test_a_repeated_instruction_changes_nothing_and_a_new_one_starts_afresh():
    reach = task(msgs.task_t.ACTION_REACH, HAND_M + [0.1, 0.0, 0.0])
    assert reaching_bytes(seed=7, again=reach) == reaching_bytes(seed=7), "the repeat for a late listener"
    reach.utime = 1_000_000  # the same reach, given anew
    assert reaching_bytes(seed=7, again=reach) != reaching_bytes(seed=7), "a new attempt: its depth misjudged afresh"


def test_at_rest_the_counts_are_the_baselines_whatever_the_arm_does():
    with Lockstep(seed=2) as sim:
        sim.add(StillArm).velocity_rad_s = np.array([0.0, 0.3, 0.0, -0.3, 0.0, 0.0, 0.0])
        subject = sim.add(Subject, SubjectParams(profile="subject_2"))
        bins = collect(sim, "NEURAL_BINS", msgs.neural_bins_t)
        sim.run_for(60.0)
    observed = np.array([counts(b) for b in bins])
    expected = rates_hz(subject.population, np.zeros(4)) * SUBJECT_2.bin_s  # counts per bin at baseline
    alive = subject.population.alive
    # gamma-Poisson: variance = mean + mean^2 cv^2; each channel's mean over the bins as a z-score
    variance = expected + expected**2 * SUBJECT_2.rate_cv**2
    z = (observed.mean(axis=0)[alive] - expected[alive]) / np.sqrt(variance[alive] / len(bins))
    assert np.abs(z).max() < 4.5
    assert np.mean(z**2) == pytest.approx(1.0, abs=0.25), "no channel modulated: z-scores of unit variance"
    assert np.all(observed[:, ~alive] == 0)


def decoded_commands(action: int, destination=(0.0, 0.0, 0.0), arm_velocity_rad_s=np.zeros(7), decoder_path=None,
                     seconds: float = 6.0, seed: int = 3, **subject) -> np.ndarray:
    """USER_COMMAND (velocity, grasp) decoded from the subject's bins while the arm is held."""
    with Lockstep(seed=seed) as sim:
        sim.add(StillArm).velocity_rad_s = arm_velocity_rad_s
        sim.add(Subject, SubjectParams(session_seed=CALIBRATION_SEED, **subject))
        sim.add(Decoder, DecoderParams(decoder_path=str(decoder_path)))
        commands = collect(sim, "USER_COMMAND", msgs.user_command_t)
        sim.publish("TASK", task(action, destination))
        sim.run_for(seconds)
    return np.array([[*c.velocity, c.grasp_velocity] for c in commands])


def cosine(a: np.ndarray, b: np.ndarray) -> float:
    return float(a @ b / np.linalg.norm(a) / np.linalg.norm(b))


def test_a_reach_decodes_toward_the_target(decoder_path):
    toward = np.array([0.05, -0.15, 0.1])
    commands = decoded_commands(msgs.task_t.ACTION_REACH, HAND_M + toward, decoder_path=decoder_path)
    mean = commands[20:].mean(axis=0)  # after the 450 ms smoothing window
    assert cosine(mean[:3], toward) > np.cos(np.radians(25))
    assert 0.05 < np.linalg.norm(mean[:3]) < 0.3, "about the 0.15 m/s the arm held back seems to need"


def test_a_misjudged_depth_moves_the_hand_along_the_line_of_sight(decoder_path):
    """At its goal already, the subject sees the hand off it along the line of sight and corrects."""
    seat_m = np.array(SubjectParams().seat_m)
    line = (HAND_M - seat_m) / np.linalg.norm(HAND_M - seat_m)
    quiet = dict(signal_noise=0.0, slow_noise=0.0)
    for seed in (1, 5):  # judged nearer, and farther
        mean = decoded_commands(msgs.task_t.ACTION_REACH, HAND_M, decoder_path=decoder_path, seed=seed,
                                depth_error_m=0.3, max_depth_error_m=0.3, **quiet)[20:].mean(axis=0)
        assert abs(cosine(mean[:3], line)) > np.cos(np.radians(25))
    judged_right = decoded_commands(msgs.task_t.ACTION_REACH, HAND_M, decoder_path=decoder_path, depth_error_m=0.0,
                                    **quiet)[20:].mean(axis=0)
    assert np.linalg.norm(judged_right[:3]) < 0.3 * np.linalg.norm(mean[:3])


def test_watching_decodes_the_seen_motion_at_the_engagement_of_observation(decoder_path):
    arm_velocity_rad_s = np.array([0.0, 0.3, 0.0, -0.3, 0.0, 0.0, 0.0])
    seen_m_s = jacobian(DESCRIPTION, NEUTRAL_RAD)[:3] @ arm_velocity_rad_s
    commands = decoded_commands(msgs.task_t.ACTION_WATCH, arm_velocity_rad_s=arm_velocity_rad_s,
                                decoder_path=decoder_path)
    mean = commands[20:].mean(axis=0)
    assert cosine(mean[:3], seen_m_s) > np.cos(np.radians(25))
    assert np.linalg.norm(mean[:3]) < 0.8 * np.linalg.norm(seen_m_s), "watching modulates less"


@pytest.mark.parametrize("params, message", [
    (dict(profile="subject_3"), "profile: 'subject_3' is not one of subject_1, subject_2"),
    (dict(visual_delay_s=-0.1), "visual_delay_s: must be >= 0"),
    (dict(depth_error_m=float("nan")), "depth_error_m: must be >= 0, not nan"),
])
def test_parameters_it_cannot_use_are_refused(params, message):
    with pytest.raises(ParamError, match=message):
        SubjectParams(**params)


def test_the_bin_rate_is_the_profiles():
    assert SubjectParams().bin_hz == pytest.approx(1e6 / 30000)
    assert SubjectParams(profile="subject_2").bin_hz == 50.0


def test_the_subject_aims_at_the_library_grasp_from_above_that_closes_the_whole_hand():
    assert aim_height_m("cube_50mm") == pytest.approx(0.03)
    assert aim_height_m("cube_25mm") == pytest.approx(0.0125), "only pinched from above: its top"
    assert aim_height_m("ball_75mm") == pytest.approx(0.01), "held just above its centre"
    assert aim_height_m("release_platform") == 0.0 and aim_height_m("no_such_type") == 0.0
