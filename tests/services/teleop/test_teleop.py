from pathlib import Path

import pytest

from ait import msgs
from ait.runtime import Lockstep, ParamError
from services.teleop import Teleop
from services.teleop.script import ScriptError, load_script
from services.teleop.service import TeleopParams

REPO = Path(__file__).resolve().parents[3]
# 100 ms out along x closing the hand, then 60 ms along y opening it: 8 ticks a loop at 50 Hz
SCRIPT = """
- {duration_s: 0.1, velocity_m_s: [0.1, 0.0, 0.0], grasp: 0.5}
- {duration_s: 0.06, velocity_m_s: [0, 0.2, 0], grasp: -1}
"""
OUT, ACROSS = ((0.1, 0.0, 0.0), 0.5), ((0.0, 0.2, 0.0), -1.0)


@pytest.fixture
def script_path(tmp_path) -> Path:
    path = tmp_path / "script.yaml"
    path.write_text(SCRIPT)
    return path


def run(params: TeleopParams, seconds: float) -> list[msgs.user_command_t]:
    commands = []
    with Lockstep() as sim:
        sim.add(Teleop, params)
        sim.tap("USER_COMMAND", lambda channel, data, now: commands.append(msgs.user_command_t.decode(data)))
        sim.run_for(seconds)
    return commands


def test_the_script_comes_out_at_the_rate_and_starts_over(script_path):
    commands = run(TeleopParams(script_path=str(script_path)), seconds=0.32)
    assert [(c.velocity, c.grasp_velocity) for c in commands] == 2 * (5 * [OUT] + 3 * [ACROSS])
    assert {b.utime - a.utime for a, b in zip(commands, commands[1:])} == {20_000}
    assert {c.source for c in commands} == {"script"}


def test_without_loop_it_falls_silent_at_the_end(script_path):
    commands = run(TeleopParams(script_path=str(script_path), loop=False), seconds=0.5)
    assert [(c.velocity, c.grasp_velocity) for c in commands] == 5 * [OUT] + 3 * [ACROSS]


def test_the_rate_is_a_parameter(script_path):
    commands = run(TeleopParams(script_path=str(script_path), rate_hz=100.0, loop=False), seconds=0.5)
    assert len(commands) == 16 and {b.utime - a.utime for a, b in zip(commands, commands[1:])} == {10_000}


def test_an_empty_script_path_is_refused_at_start():
    with Lockstep() as sim:
        sim.add(Teleop)
        with pytest.raises(ParamError, match="teleop.script_path: is empty"):
            sim.start()


def test_the_rigs_script_loads():
    assert load_script(REPO / "teleop" / "reach_and_grasp.yaml").duration_us == 9_000_000


@pytest.mark.parametrize("text, message", [
    ("- {duration_s: 1, velocity_m_s: [0, 0, 0], grasp: 0", r"not valid YAML"),
    ("duration_s: 1", r"expected a non-empty list of segments"),
    ("[]", r"expected a non-empty list of segments"),
    ("- 3", r"\[0\]: expected a mapping with duration_s, velocity_m_s, grasp, got 3"),
    ("- {duration_s: 1, velocity_m_s: [0, 0, 0]}", r"\[0\]\.grasp: missing"),
    ("- {duration_s: 1, velocity_m_s: [0, 0, 0], grasp: 0, speed: 1}", r"\[0\]\.speed: unknown field"),
    ("- {duration_s: 0, velocity_m_s: [0, 0, 0], grasp: 0}", r"\[0\]\.duration_s: expected a number >= 1e-06 s"),
    ("- {duration_s: 1, velocity_m_s: [0, 0], grasp: 0}", r"\[0\]\.velocity_m_s: expected 3 numbers"),
    ("- {duration_s: 1, velocity_m_s: [3, 0, 0], grasp: 0}", r"\[0\]\.velocity_m_s: faster than the contract's 2"),
    ("- {duration_s: 1, velocity_m_s: [0, 0, 0], grasp: 0}\n- {duration_s: 1, velocity_m_s: [0, 0, 0], grasp: 2}",
     r"\[1\]\.grasp: expected a number in -1..1, got 2"),
], ids=["yaml", "mapping", "empty", "item", "missing", "unknown", "duration", "velocity", "speed", "grasp"])
def test_a_bad_script_is_refused_naming_the_file_field_and_reason(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ScriptError, match=f"^{path}: {message}"):
        load_script(path)


def test_a_missing_script_is_refused(tmp_path):
    with pytest.raises(ScriptError, match="nope.yaml: cannot read: No such file"):
        load_script(tmp_path / "nope.yaml")
