"""The rig config: which services run with which parameters, from YAML and overrides, checked,
written back, pickled; and the one lockstep rig built from it."""

import pickle
from dataclasses import replace

import pytest

from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from ait.runtime.params import ParamError
from services import load
from tests.study.scripted import SCRIPTED


def test_the_services_run_in_the_rigs_start_order_with_the_objects_source_they_are_given():
    config = RigConfig(services=("trials", "subject", "assist", "servo", "emulator"), objects_from="vision")
    assert config.names == ("emulator", "servo", "assist", "camera", "perception", "subject", "trials")
    assert replace(config, objects_from="ground_truth").names[3] == "sim_objects"
    assert RigConfig(services=(SCRIPTED, "servo"), objects_from="none").names == ("servo", SCRIPTED)


def test_every_service_that_runs_has_its_parameters_and_the_defaults_where_none_were_given():
    config = RigConfig(services=("servo", "assist"), objects_from="none")
    assert set(config.params) == {"servo", "assist"}
    assert config.params_of("assist") == load("assist").Params()
    assert config.params_of("decoder") == load("decoder").Params(), "a registered service not in the rig"


def test_a_file_and_overrides_set_nested_parameters_over_the_base(tmp_path):
    path = tmp_path / "rig.yaml"
    path.write_text("seed: 4\nobjects_from: ground_truth\nassist:\n  alpha_min: 0.3\n  hand: {release_threshold: 0.5}\n"
                    "servo: {deadman_timeout_s: 0.2}\n")
    config = RigConfig.load(path, ["assist.hand.close_threshold=0.25", "servo.workspace_lower_m=[0.2, -0.6, 0.05]"])
    assist, servo = config.params_of("assist"), config.params_of("servo")
    assert (config.seed, config.objects_from, assist.alpha_min) == (4, "ground_truth", 0.3)
    assert (assist.hand.release_threshold, assist.hand.close_threshold) == (0.5, 0.25)
    assert assist.hand.close_distance_m == load("assist").Params().hand.close_distance_m, "the rest kept"
    assert (servo.deadman_timeout_s, servo.workspace_lower_m) == (0.2, (0.2, -0.6, 0.05))
    assert "sim_objects" in config.names


@pytest.mark.parametrize("text, overrides, message", [
    ("asist: {alpha_min: 0.3}\n", (), r"^{path}: asist: no such service: unknown service 'asist'"),
    ("assist: {alpha_minimum: 0.3}\n", (), r"^{path}: assist.alpha_minimum: unknown parameter of AssistParams"),
    ("assist: {hand: {release_threshold: high}}\n", (), r"^{path}: assist.hand.release_threshold: expected a number"),
    ("assist: {alpha_min: 1.5}\n", (), r"^{path}: assist.alpha_min: must be in \(0, 1\), not 1.5$"),
    ("assist: {hand: 2}\n", (), r"^{path}: assist.hand: expected a mapping of parameters, got 2$"),
    ("objects_from: lidar\n", (), r"^{path}: objects_from: 'lidar' is not one of vision, ground_truth, none$"),
    ("services: [emulator, sim_objects]\n", (), r"^{path}: services: sim_objects gives OBJECTS: choose it with "),
    ("services: [emulator, gripper]\n", (), r"^{path}: services: no such service: unknown service 'gripper'"),
    ("seed: -1\n", (), r"^{path}: seed: expected a whole number >= 0, got -1$"),
    ("", ("servo.deadman_timeout_s=soon",), r"^--set: servo.deadman_timeout_s: expected a number, got 'soon'$"),
    ("- a list\n", (), r"^{path}: a config is a YAML mapping$"),
])
def test_a_bad_key_or_value_is_refused_with_the_file_the_key_and_the_reason(tmp_path, text, overrides, message):
    path = tmp_path / "rig.yaml"
    path.write_text(text)
    with pytest.raises(ParamError, match=message.replace("{path}", str(path))):
        RigConfig.load(path, overrides)


def test_it_round_trips_through_its_yaml_and_pickles(tmp_path):
    config = RigConfig.load(None, ["assist.mode=ait", "assist.breakaway.hold_s=0.7", "seed=9", "teleop.speed_m_s=0.05"])
    path = tmp_path / "written.yaml"
    path.write_text(config.to_yaml())
    assert RigConfig.load(path) == config
    assert pickle.loads(pickle.dumps(config)) == config
    assert "teleop" in config.params, "a section for a service this rig does not run is kept for another's"
    assert "workspace_lower_m: [0.2, -0.7, 0.03]" in config.to_yaml(), "every value written out"


def test_a_command_may_keep_its_own_services_over_the_files(tmp_path):
    path = tmp_path / "rig.yaml"
    path.write_text("services: [emulator, servo, assist]\nobjects_from: vision\nmonitor: {silence_timeout_s: 2}\n")
    base = RigConfig(services=("monitor",), objects_from="none")
    config = RigConfig.load(path, base=base, fixed=("services", "objects_from"))
    assert config.names == ("monitor",) and config.params_of("monitor").silence_timeout_s == 2.0


def test_compose_builds_the_configs_services_with_their_parameters_on_its_seed():
    config = RigConfig(services=("servo", SCRIPTED), objects_from="none", seed=7).updated(
        {"servo": {"deadman_timeout_s": 0.3}, "scripted_experimenter": {"object": "cube_25mm"}}, "test")
    with compose(config) as sim:
        assert [host.name for host in sim.hosts] == ["servo", "scripted_experimenter"]
        assert sim.service("servo").params.deadman_timeout_s == 0.3
        assert sim.service("scripted_experimenter").params.object == "cube_25mm", "a module:Class service too"
        assert sim.seed == 7
