from dataclasses import dataclass

import pytest

from ait.runtime.params import ParamError, build_params, describe, load_config, param


@dataclass(frozen=True)
class ServoParams:
    deadman_timeout_s: float = param(0.15, "stop after this long without a target")
    joints: int = param(7, "number of joints")
    gravity_compensation: bool = param(True, "add gravity torques")
    workspace_min_m: tuple[float, float, float] = param((0.2, -0.8, 0.0), "workspace box corner")
    profile: str = param("free", "compliance profile")
    limits_rad_s: tuple[float, ...] = param((0.75, 0.75), "velocity limits")


def test_defaults_then_config_section_then_overrides():
    params = build_params(ServoParams, {"deadman_timeout_s": 0.2, "joints": 6},
                          ["joints=5", "workspace_min_m=[0, 0, 0.1]", "limits_rad_s=[1, 2, 3]"])
    assert params == ServoParams(deadman_timeout_s=0.2, joints=5, workspace_min_m=(0.0, 0.0, 0.1),
                                 limits_rad_s=(1.0, 2.0, 3.0))


def test_an_int_is_taken_for_a_float_but_nothing_else_is_converted():
    assert build_params(ServoParams, {"deadman_timeout_s": 1}).deadman_timeout_s == 1.0
    with pytest.raises(ParamError, match="'joints': expected int, got 7.5"):
        build_params(ServoParams, {"joints": 7.5})
    with pytest.raises(ParamError, match="expected a number, got True"):
        build_params(ServoParams, {"deadman_timeout_s": True})
    with pytest.raises(ParamError, match="expected bool"):
        build_params(ServoParams, {}, ["gravity_compensation=1"])
    with pytest.raises(ParamError, match="expected 3 values, got 2"):
        build_params(ServoParams, {"workspace_min_m": [0, 1]})


def test_an_unknown_key_names_the_source_and_the_known_keys():
    with pytest.raises(ParamError,
                       match=r"rig.yaml: unknown parameter 'deadman_s' for ServoParams \(known: .*deadman_timeout_s"):
        build_params(ServoParams, {"deadman_s": 0.1}, source="rig.yaml")
    with pytest.raises(ParamError, match="--set 'joints': expected key=value"):
        build_params(ServoParams, {}, ["joints"])


def test_config_files(tmp_path):
    good = tmp_path / "rig.yaml"
    good.write_text("servo:\n  joints: 6\nemulator:\n  gui: true\n")
    assert load_config(good)["servo"] == {"joints": 6}
    assert load_config(None) == {}
    bad = tmp_path / "bad.yaml"
    bad.write_text("- just\n- a list\n")
    with pytest.raises(ParamError, match="bad.yaml: a config is a mapping"):
        load_config(bad)
    broken = tmp_path / "broken.yaml"
    broken.write_text("servo: {joints: [}\n")
    with pytest.raises(ParamError, match="broken.yaml: cannot read config"):
        load_config(broken)
    with pytest.raises(ParamError, match="missing.yaml: cannot read config"):
        load_config(tmp_path / "missing.yaml")


def test_describe_lists_every_parameter_with_its_doc():
    rows = {name: (default, doc) for name, _, default, doc in describe(ServoParams)}
    assert rows["deadman_timeout_s"] == (0.15, "stop after this long without a target")
    assert len(rows) == 6


def test_mutable_defaults_are_refused():
    with pytest.raises(TypeError, match="use a tuple"):
        param([1, 2], "a list")
