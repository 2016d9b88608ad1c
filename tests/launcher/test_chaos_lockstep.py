"""``ait rig chaos``'s lockstep cases: excursions past limits on hand-made values, the adversarial
user's scripts, and (slow) an adversarial trial, a lossy ARAT block and an upstream kill on the real
services."""

import dataclasses

import numpy as np
import pytest
import yaml

from ait import msgs
from ait.launcher.chaos_lockstep import (
    FULL_SPEED_M_S,
    SEGMENT_S,
    LimitWatch,
    adversarial_report,
    adversarial_rig,
    adversarial_script,
    adversarial_trial,
    excursion,
    loss_block,
    pair_seed,
    upstream_kill,
    upstream_report,
)
from ait.robot.description import load_description
from ait.study.runner import StudyConfig, decoder_file, study_rig
from services.teleop.script import load_script


def test_an_excursion_is_the_farthest_distance_outside_the_box_along_any_axis():
    lower, upper = np.array([0.0, -1.0]), np.array([1.0, 1.0])
    assert excursion(np.array([0.5, 0.0]), lower, upper) == 0.0
    assert excursion(np.array([1.0, -1.0]), lower, upper) == 0.0, "on the faces is inside"
    assert excursion(np.array([1.25, 0.0]), lower, upper) == 0.25
    assert excursion(np.array([-0.1, -1.5]), lower, upper) == 0.5, "the farther of two axes outside"
    assert excursion(np.array([[0.5, 0.0], [0.5, 1.125]]), lower, upper) == 0.125, "over samples too"


def test_the_watch_names_the_joint_past_its_limit_and_the_wrist_force_then():
    watch = LimitWatch((np.zeros(3), np.ones(3)), 0.002)
    watch.servo = type("NoReference", (), {"q_ref": None})()
    limits = load_description().arm.position_limits_rad
    ft, state = msgs.wam_ft_t(), msgs.wam_state_t()
    ft.force, state.safety = [3.0, 0.0, 4.0], state.SAFETY_ACTIVE
    watch.on_message("WAM_FT", ft.encode(), 0)
    for j6_past_rad in (0.001, 0.002, 0.0015):
        state.position = [*limits[:5, 0], limits[5, 0] - j6_past_rad, limits[6, 0]]
        watch.on_message("WAM_STATE", state.encode(), 0)
    summary = watch.summary()
    assert summary["excursion_joint"] == 6 and summary["excursion_force_n"] == 5.0
    assert summary["joint_excursion_rad"] == pytest.approx(0.002) and summary["violations"] == 1
    result = {**summary, "mode": "dc", "handler_errors": 0}
    assert "farthest 2.0 mrad: J6 x2, the wrist force then p50 5 N)" in adversarial_report([result, result], 20.0)


def test_an_adversarial_script_goes_at_full_speed_in_random_directions_and_teleop_loads_it(tmp_path):
    segments = adversarial_script(np.random.default_rng(3), seconds=20.0)
    durations = [s["duration_s"] for s in segments]
    assert sum(durations) >= 20.0 > sum(durations[:-1])
    assert all(SEGMENT_S[0] - 1e-3 <= d <= SEGMENT_S[1] + 1e-3 for d in durations)
    assert np.allclose([np.linalg.norm(s["velocity_m_s"]) for s in segments], FULL_SPEED_M_S)
    directions = np.array([s["velocity_m_s"] for s in segments]) / FULL_SPEED_M_S
    assert np.all(np.abs(directions.mean(axis=0)) < 0.5) and len({s["grasp"] for s in segments}) == 3
    path = tmp_path / "script.yaml"
    path.write_text(yaml.safe_dump(segments))
    assert len(load_script(path).segments) == len(segments), "the contract's teleop takes it as it is"
    assert adversarial_script(np.random.default_rng(3), 20.0) == segments
    assert pair_seed(0, 1) != pair_seed(0, 2) and pair_seed(0, 1) == pair_seed(0, 1)


@pytest.mark.slow
def test_an_adversarial_user_keeps_the_arm_within_its_limits_in_both_modes(tmp_path):
    results = [adversarial_trial(adversarial_rig(), 0, 0, mode, 6.0, tmp_path) for mode in ("dc", "ait")]
    for result in results:
        assert result["samples"] == 3000 and result["handler_errors"] == 0
        assert result["violations"] == 0 and result["faults"] == [], result
    assert len(list(tmp_path.glob("script_*.yaml"))) == 1, "one script for the pair"
    again = adversarial_trial(adversarial_rig(), 0, 0, "dc", 6.0, tmp_path)
    assert again == results[0], "reproducible for a seed"


@pytest.mark.slow
def test_a_lossy_block_loses_what_it_injects_on_the_same_seeds(tmp_path):
    lossless = StudyConfig(protocol="arat", subject=1, modes=("ait",), trials=1, seed=1, time_limit_s=20.0)
    lossy = dataclasses.replace(lossless, rig=lossless.rig.updated({"inject_loss": {"USER_COMMAND": 0.2}}, "test"))
    decoder_path = decoder_file(lossless.profile, 1, tmp_path)
    results = [loss_block(config, "cube_50mm", decoder_path) for config in (lossless, lossy)]
    assert [r["lossy"] for r in results] == [False, True] and [r["trials"] for r in results] == [1, 1]
    assert results[0]["dropped"] == 0
    # the assist and the experimenter each lose a fifth of the decoder's commands (one per bin), on their own
    commands = results[1]["samples"] / 500 / lossy.profile.bin_s
    assert 2 * 0.15 * commands < results[1]["dropped"] < 2 * 0.25 * commands
    assert results[0]["violations"] == results[1]["violations"] == 0


@pytest.mark.slow
def test_a_killed_assist_stops_the_hand_within_300_ms_and_the_report_says_so(tmp_path):
    decoder_path = decoder_file(StudyConfig(protocol="arat", subject=1).profile, 0, tmp_path)
    result = upstream_kill(study_rig(), 0, 0, "assist", decoder_path)
    assert result["speed_m_s"] > 0.03 and result["killed_after_s"] > 1.5
    assert result["stop_s"] is not None and result["stop_s"] < 0.3, result
    assert 0.0 < result["path_m"] < 0.03
    others = [{**result, "service": name} for name in ("decoder", "subject")]
    report = upstream_report([result, *others])
    assert report.count(" ok") == 3 and f"{result['stop_s'] * 1e3:.0f} / {result['stop_s'] * 1e3:.0f} ms" in report
