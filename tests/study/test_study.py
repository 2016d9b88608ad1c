"""Studies in lockstep: the rig's services composed per block, scored from the bus, written out.

The scripted experimenter (:mod:`.scripted`) gives known events, so the records are checked value by
value; the trials service, once registered, runs a short real study through ``ait study``.
"""

import csv
import json
from dataclasses import replace
from pathlib import Path

import pytest

from ait.cli import main
from ait.rig.config import RigConfig
from ait.runtime.params import ParamError
from ait.study.files import write_study
from ait.study.runner import StudyConfig, block_rig, block_seed, run_study, study_rig
from tests.study.scripted import DESTINATION_M, SCRIPTED

CONFIG = StudyConfig("arat", 1, ("dc",), trials=1, seed=4, objects=("cube_50mm",), rig=study_rig(SCRIPTED),
                     experimenter=SCRIPTED)


@pytest.fixture(scope="module")
def scripted_study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    return run_study(CONFIG, folder), folder


def test_a_block_is_scored_from_the_experimenters_events_and_the_arms_path(scripted_study):
    result, _ = scripted_study
    [record], [trial] = result.records, result.trials
    assert {k: record[k] for k in ("protocol", "subject", "mode", "object", "trial", "seed")} == \
        {"protocol": "arat", "subject": 1, "mode": "dc", "object": "cube_50mm", "trial": 0, "seed": 4}
    assert (record["success"], record["completion_s"], record["first_grasp_s"], record["drops"]) == \
        (True, 4.0, 1.5, 1)
    assert 40 <= len(trial.t_s) <= 201, "4 s of the arm at 50 Hz"
    assert 0.05 < record["path_length_m"] < 2.0 and record["submovements"] >= 1, "the subject moved"
    assert trial.destination_m.tolist() == list(DESTINATION_M)
    assert trial.object_start_m[:2] == pytest.approx([0.5, 0.1], abs=0.01), "the scene's cube_50mm"


def test_the_same_seed_gives_the_same_records(scripted_study, tmp_path):
    again = run_study(CONFIG, tmp_path)
    assert again.records == scripted_study[0].records


def test_the_study_folder_holds_records_table_and_plot(scripted_study):
    result, folder = scripted_study
    paths = write_study(result, folder, "test", CONFIG.rig)
    assert {path.name for path in paths} == {"records.jsonl", "records.csv", "summary.md", "rig.yaml",
                                             "trajectories_cube_50mm.png"}
    assert RigConfig.load(folder / "rig.yaml") == CONFIG.rig, "the rig config comes back from its file"
    assert [json.loads(line) for line in (folder / "records.jsonl").read_text().splitlines()] == result.records
    with (folder / "records.csv").open() as stream:
        assert [row["completion_s"] for row in csv.DictReader(stream)] == ["4.0"]
    assert "| Subject 1 | cube_50mm | 1/1 (100 %) |" in (folder / "summary.md").read_text()
    assert (folder / "trajectories_cube_50mm.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_command_refuses_an_object_the_protocol_lacks(capsys):
    assert main(["study", "arat", "--objects", "block_wood"]) == 2
    assert "arat has no object block_wood" in capsys.readouterr().err


def study_records(out: Path, *args: str) -> list[dict]:
    """``ait study arat ARGS --out OUT``'s records, the command having succeeded."""
    assert main(["study", "arat", *args, "--out", str(out)]) == 0
    return [json.loads(line) for line in (out / "records.jsonl").read_text().splitlines()]


@pytest.mark.slow
def test_a_short_arat_study_with_the_trials_service(tmp_path, capsys):
    out = tmp_path / "study"
    records = study_records(out, "--subject", "1", "--modes", "ait,dc", "--trials", "1", "--seed", "0",
                            "--objects", "cube_50mm", "--time-limit-s", "12")
    assert [(r["mode"], r["trial"]) for r in records] == [("ait", 0), ("dc", 0)]
    for r in records:
        assert r["outcome"] in ("SUCCESS", "FAILURE", "TIMEOUT")
        assert r["duration_s"] <= 12.0 + 1e-6 and r["path_length_m"] > 0
        assert (r["completion_s"] is not None) == r["success"]
    printed = capsys.readouterr().out
    assert "| Subject 1 | cube_50mm |" in printed and "cannot rate difficulty" in printed
    assert (out / "trajectories_cube_50mm.png").exists()
    assert (out / "decoder_subject_1_seed0.npz").exists(), "calibrated on first use, kept beside the results"


def test_realtime_takes_one_mode_and_starts_the_trials_service_with_the_blocks_parameters(capsys):
    from ait.study.realtime import trials_command

    assert main(["study", "arat", "--realtime", "--modes", "ait,dc"]) == 2
    assert "give one mode" in capsys.readouterr().err
    config = StudyConfig("box_and_blocks", 1, ("dc",), trials=2, time_limit_s=60.0)
    assert trials_command(config, "block", "dc") == [
        "ait", "run", "trials", "--set", "protocol=box_and_blocks", "--set", "object=block", "--set", "mode=dc",
        "--set", "trials=2", "--set", "time_limit_s=60"]


@pytest.mark.slow
@pytest.mark.network
def test_a_realtime_study_starts_each_blocks_own_rig_and_stops_it(tmp_path, capsys):
    out = tmp_path / "study"
    records = study_records(out, "--realtime", "--start-rig", "--modes", "dc", "--trials", "1", "--seed", "2",
                            "--objects", "cube_50mm,cube_25mm", "--time-limit-s", "5")
    assert [(r["mode"], r["object"], r["seed"]) for r in records] == [("dc", "cube_50mm", 2), ("dc", "cube_25mm", 2)]
    assert all(r["outcome"] in ("SUCCESS", "FAILURE", "TIMEOUT") and r["path_length_m"] > 0 for r in records)
    rigs = (out / "rigs.out").read_text()
    assert rigs.count("exit codes:") == 2, "each block's rig was started and stopped"
    assert "decoder_subject_1_seed2.npz" in rigs, "with the study's decoder, as in lockstep"
    assert "sim_objects" in rigs and "logger" not in rigs
    assert main(["study", "arat", "--start-rig"]) == 2
    assert "--start-rig goes with --realtime" in capsys.readouterr().err


def test_the_same_trials_run_two_ways_are_drawn_side_by_side(scripted_study, tmp_path):
    from ait.study.plots import plot_side_by_side

    result, _ = scripted_study
    pairs = list(zip(result.records, result.trials))
    path = plot_side_by_side({"lockstep": pairs, "real time": pairs}, tmp_path / "paths.png", "title")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_block_is_the_studys_rig_with_the_blocks_parameters_over_it():
    rig = RigConfig.load(None, ["assist.alpha_min=0.3", "assist.mode=dc", "servo.deadman_timeout_s=0.2"], study_rig())
    config = StudyConfig("arat", 2, ("ait",), trials=2, seed=5, objects=("cube_25mm",), rig=rig)
    block = block_rig(config, "cube_25mm", "ait", Path("decoder.npz"))
    assist = block.params_of("assist")
    assert (assist.alpha_min, assist.mode) == (0.3, "ait"), "the config's parameters, the block's mode"
    assert assist.release_area_m is not None and block.params_of("servo").deadman_timeout_s == 0.2
    assert (block.params_of("subject").profile, block.params_of("decoder").expected_channels) == ("subject_2", 384)
    assert block.params_of("trials").object == "cube_25mm" and block.seed == block_seed(5, "arat", "cube_25mm", "ait")


def test_a_study_needs_its_experimenter_and_the_bci_in_the_rig():
    with pytest.raises(ParamError, match="services: a study runs .*; the rig lacks subject, decoder"):
        StudyConfig("arat", 1, rig=replace(study_rig(), services=("emulator", "servo", "assist", "trials")))


def test_the_command_refuses_a_bad_parameter_with_where_it_came_from_and_its_key(capsys, tmp_path):
    assert main(["study", "arat", "--set", "assist.alpha_min=2"]) == 2
    assert "ait study: --set: assist.alpha_min: must be in (0, 1), not 2.0" in capsys.readouterr().err
    config = tmp_path / "rig.yaml"
    config.write_text("assist:\n  hand: {squeez: 1}\n")
    assert main(["study", "arat", "--config", str(config)]) == 2
    assert f"ait study: {config}: assist.hand.squeez: unknown parameter of HandAssistParams" in capsys.readouterr().err
