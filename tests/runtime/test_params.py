from dataclasses import dataclass

import pytest

from ait.runtime.params import ParamError, as_mapping, build_params, describe, nested_overrides, param, read_yaml


@dataclass(frozen=True)
class LoopParams:
    gain: float = param(2.0, "the loop's gain")
    window: int = param(5, "samples averaged")

    def __post_init__(self):
        if not self.gain > 0:
            raise ParamError(f"must be positive, not {self.gain}", "gain")


@dataclass(frozen=True)
class ServoParams:
    deadman_timeout_s: float = param(0.15, "stop after this long without a target")
    joints: int = param(7, "number of joints")
    gravity_compensation: bool = param(True, "add gravity torques")
    workspace_min_m: tuple[float, float, float] = param((0.2, -0.8, 0.0), "workspace box corner")
    profile: str = param("free", "compliance profile")
    limits_rad_s: tuple[float, ...] = param((0.75, 0.75), "velocity limits")
    loop: LoopParams = param(LoopParams(), "the inner loop")


def test_defaults_then_config_section_then_overrides():
    params = build_params(ServoParams, {"deadman_timeout_s": 0.2, "joints": 6, "loop": {"window": 3}},
                          ["joints=5", "workspace_min_m=[0, 0, 0.1]", "limits_rad_s=[1, 2, 3]", "loop.gain=4"])
    assert params == ServoParams(deadman_timeout_s=0.2, joints=5, workspace_min_m=(0.0, 0.0, 0.1),
                                 limits_rad_s=(1.0, 2.0, 3.0), loop=LoopParams(gain=4.0, window=3))


def test_an_int_is_taken_for_a_float_but_nothing_else_is_converted():
    assert build_params(ServoParams, {"deadman_timeout_s": 1}).deadman_timeout_s == 1.0
    with pytest.raises(ParamError, match="config: joints: expected int, got 7.5"):
        build_params(ServoParams, {"joints": 7.5})
    with pytest.raises(ParamError, match="expected a number, got True"):
        build_params(ServoParams, {"deadman_timeout_s": True})
    with pytest.raises(ParamError, match="--set: gravity_compensation: expected bool"):
        build_params(ServoParams, {}, ["gravity_compensation=1"])
    with pytest.raises(ParamError, match="expected 3 values, got 2"):
        build_params(ServoParams, {"workspace_min_m": [0, 1]})


def test_an_unknown_key_names_the_source_the_key_and_the_known_keys():
    with pytest.raises(ParamError, match=r"^rig.yaml: deadman_s: unknown parameter of ServoParams \(known: "
                                         r"deadman_timeout_s, joints, .*, loop\)$"):
        build_params(ServoParams, {"deadman_s": 0.1}, source="rig.yaml")
    with pytest.raises(ParamError, match=r"^rig.yaml: loop.gian: unknown parameter of LoopParams \(known: gain, "
                                         r"window\)$"):
        build_params(ServoParams, {"loop": {"gian": 1}}, source="rig.yaml")
    with pytest.raises(ParamError, match="--set: expected key=value or section.key=value, got 'joints'"):
        build_params(ServoParams, {}, ["joints"])


def test_a_section_takes_a_mapping_and_keeps_what_it_does_not_set():
    assert build_params(ServoParams, {"loop": None}).loop == LoopParams()
    assert build_params(ServoParams, {}, ["loop.window=9"]).loop == LoopParams(gain=2.0, window=9)
    with pytest.raises(ParamError, match="^rig.yaml: loop: expected a mapping of parameters, got 3$"):
        build_params(ServoParams, {"loop": 3}, source="rig.yaml")
    with pytest.raises(ParamError, match="^--set: loop: is set both as a value and as a section$"):
        build_params(ServoParams, {}, ["loop=1", "loop.gain=2"])


def test_a_value_the_params_class_refuses_names_its_full_key():
    with pytest.raises(ParamError, match="^rig.yaml: loop.gain: must be positive, not -1.0$"):
        build_params(ServoParams, {"loop": {"gain": -1}}, source="rig.yaml")
    with pytest.raises(ParamError, match="^--set: loop.gain: must be positive, not 0.0$"):
        build_params(ServoParams, {}, ["loop.gain=0"])


def test_overrides_nest_by_their_dotted_paths():
    assert nested_overrides(["a=1", "b.c=[1, 2]", "b.d=x"]) == {"a": 1, "b": {"c": [1, 2], "d": "x"}}


def test_config_files(tmp_path):
    good = tmp_path / "rig.yaml"
    good.write_text("servo:\n  joints: 6\nemulator:\n  gui: true\n")
    assert read_yaml(good)["servo"] == {"joints": 6}
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    assert read_yaml(empty) == {}
    bad = tmp_path / "bad.yaml"
    bad.write_text("- just\n- a list\n")
    with pytest.raises(ParamError, match="bad.yaml: a config is a YAML mapping"):
        read_yaml(bad)
    broken = tmp_path / "broken.yaml"
    broken.write_text("servo: {joints: [}\n")
    with pytest.raises(ParamError, match="broken.yaml: cannot read"):
        read_yaml(broken)
    with pytest.raises(ParamError, match="missing.yaml: cannot read"):
        read_yaml(tmp_path / "missing.yaml")


def test_describe_lists_every_parameter_with_its_doc_sections_flattened():
    rows = {name: (default, doc) for name, _, default, doc in describe(ServoParams)}
    assert rows["deadman_timeout_s"] == (0.15, "stop after this long without a target")
    assert rows["loop.gain"] == (2.0, "the loop's gain")
    assert len(rows) == 8


def test_as_mapping_gives_plain_yaml_data_that_builds_the_same_params():
    params = build_params(ServoParams, {"joints": 6, "loop": {"gain": 3}})
    data = as_mapping(params)
    assert data["workspace_min_m"] == [0.2, -0.8, 0.0] and data["loop"] == {"gain": 3.0, "window": 5}
    assert build_params(ServoParams, data) == params


def test_mutable_defaults_are_refused():
    with pytest.raises(TypeError, match="use a tuple"):
        param([1, 2], "a list")
