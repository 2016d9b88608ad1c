from ait.cli import main
from ait.tools.logs import summarize

NOISY = ["tests.fixtures.services:NoisySource", "tests.fixtures.services:NoisyFilter"]


def test_lockstep_records_a_log_that_ait_log_reads(tmp_path, capsys):
    log = tmp_path / "run.lcmlog"
    assert main(["lockstep", *NOISY, "--seconds", "2", "--seed", "3", "--record", str(log)]) == 0
    channels = summarize(log).channels
    assert channels["USER_COMMAND"].count == 100  # 50 Hz over 2 s
    assert channels["SERVO_TARGET"].count == 1000  # 500 Hz
    assert main(["log", str(log)]) == 0
    assert "SERVO_TARGET" in capsys.readouterr().out


def test_overrides_go_to_the_named_service_only(tmp_path, capsys):
    config = tmp_path / "rig.yaml"
    config.write_text("monitor:\n  silence_timeout_s: 2\n")
    assert main(["lockstep", "monitor", *NOISY, "--seconds", "1", "--config", str(config),
                 "--set", "monitor.expected=[servo]"]) == 0
    assert main(["lockstep", "monitor", "--seconds", "1", "--set", "monitor.nope=1"]) == 2
    assert "--set: monitor.nope: unknown parameter of MonitorParams" in capsys.readouterr().err


def test_services_lists_channels_tasks_and_parameters(capsys):
    assert main(["services"]) == 0
    out = capsys.readouterr().out
    assert "monitor: Watches the heartbeats" in out
    assert "in   HEARTBEAT -> on_heartbeat" in out
    assert "param silence_timeout_s (float; default 3.0)" in out


def test_lockstep_runs_the_configs_services_when_it_names_none(tmp_path, capsys):
    config = tmp_path / "rig.yaml"
    config.write_text(f"services: [monitor, '{NOISY[0]}']\nobjects_from: none\nmonitor: {{silence_timeout_s: 2}}\n")
    assert main(["lockstep", "--config", str(config), "--seconds", "1"]) == 0
    assert f"ran monitor, {NOISY[0]} for 1.0 s" in capsys.readouterr().out


def test_lockstep_wants_services_or_a_config(capsys):
    assert main(["lockstep", "--seconds", "1"]) == 2
    assert "name the services to run, or give the rig config" in capsys.readouterr().err
