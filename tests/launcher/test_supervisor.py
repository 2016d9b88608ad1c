"""The supervisor with real processes: merged output, restarts by policy, backoff, and stopping."""

import os
import signal
import sys
import textwrap
import threading
import time

import pytest
import yaml

from ait.config_error import EXIT_CONFIG
from ait.launcher.compose import load_compose
from ait.launcher.supervisor import Backoff, Supervisor, exit_status
from tests.fixtures.output import Lines

SLEEPER = "import os, time; print('up', os.getpid()); time.sleep(60)"


def python(code: str) -> list[str]:
    return [sys.executable, "-u", "-c", textwrap.dedent(code)]


class InProcess:
    """A supervisor running in a thread of the test, its output kept line by line."""

    def __init__(self, compose, **options):
        self.out = Lines()
        self.codes = None
        self._supervisor = Supervisor(compose.select(), cwd=compose.project_dir, out=self.out, **options)
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        self.codes = self._supervisor.run()

    def pids(self, name: str, count: int = 1, timeout_s: float = 5.0) -> list[int]:
        """The pids of the first ``count`` starts of service ``name``."""
        return [int(m[1]) for m in self.out.wait_for(rf"started {name} \(pid (\d+)\)", count, timeout_s)]

    def join(self, timeout_s: float = 10.0) -> dict[str, int]:
        self._thread.join(timeout_s)
        assert not self._thread.is_alive(), f"the supervisor did not return:\n{self.out}"
        return self.codes

    def stop(self) -> dict[str, int]:
        self._supervisor.stop()
        return self.join()


@pytest.fixture
def supervise(compose_file):
    """Starts a supervisor on a compose file of these services; stops it at the end of the test."""
    running = []

    def start(services: dict, **options) -> InProcess:
        compose = load_compose(compose_file(yaml.safe_dump({"services": services})))
        running.append(InProcess(compose, **options))
        return running[-1]

    yield start
    for rig in running:
        rig.stop()


def test_output_is_merged_with_aligned_prefixes_and_commands_get_their_environment(supervise, tmp_path):
    rig = supervise({
        "a": {"command": python("import os; print(os.environ['GREETING'], 'from', os.getcwd())"),
              "environment": {"GREETING": "hello"}},
        "long_name": {"command": python("print('one'); print('two')")},
    })
    assert rig.join() == {"a": 0, "long_name": 0}
    assert f"a         | hello from {tmp_path}" in rig.out.lines
    assert rig.out.lines.index("long_name | one") < rig.out.lines.index("long_name | two")
    assert all(line.index(" | ") == len("long_name") for line in rig.out.lines), rig.out
    assert "rig       | exit codes: a 0, long_name 0" in rig.out.lines


@pytest.mark.parametrize("restart", ["always", "on-failure", "unless-stopped"])
def test_a_killed_service_is_restarted(supervise, restart):
    rig = supervise({"svc": {"command": python(SLEEPER), "restart": restart}})
    first, = rig.pids("svc")
    os.kill(first, signal.SIGKILL)
    rig.out.wait_for(r"svc killed by SIGKILL after .* s; restarting in 0.5 s")
    assert rig.pids("svc", count=2)[1] != first
    assert exit_status(rig.stop()) == 0


def test_a_killed_service_is_not_restarted_under_no(supervise):
    rig = supervise({"svc": {"command": python(SLEEPER), "restart": "no"}})
    os.kill(rig.pids("svc")[0], signal.SIGKILL)
    assert rig.join() == {"svc": -signal.SIGKILL}, "nothing left to run: the supervisor returns"
    assert len(rig.out.matches("started svc")) == 1
    assert rig.out.matches(r"svc killed by SIGKILL after .*; not restarted \(restart: no\)")


def test_on_failure_restarts_up_to_its_limit_and_not_after_a_clean_exit(supervise):
    rig = supervise({"failing": {"command": python("raise SystemExit(3)"), "restart": "on-failure:2"},
                     "done": {"command": python("pass"), "restart": "on-failure"}},
                    backoff=Backoff(initial_s=0.05))
    assert rig.join() == {"failing": 3, "done": 0}
    assert len(rig.out.matches("started failing")) == 3
    assert len(rig.out.matches("started done")) == 1


def test_the_delay_doubles_while_a_service_keeps_crashing_up_to_its_cap(supervise):
    rig = supervise({"crashing": {"command": python("import time; print(time.monotonic()); raise SystemExit(1)"),
                                  "restart": "always"}},
                    backoff=Backoff(initial_s=0.2, cap_s=0.8))
    starts = [float(m[1]) for m in rig.out.wait_for(r"crashing \| ([\d.]+)$", count=5)]
    delays = [float(m[1]) for m in rig.out.matches(r"restarting in ([\d.]+) s")][:4]
    assert delays == [0.2, 0.4, 0.8, 0.8]
    gaps = [later - earlier for earlier, later in zip(starts, starts[1:])]
    assert all(delay <= gap < delay + 0.5 for delay, gap in zip(delays, gaps)), gaps


def test_the_delay_starts_again_after_a_service_ran_for_a_while(supervise):
    third_run_lasts = """
        import pathlib, time
        runs = pathlib.Path("runs")
        runs.write_text(runs.read_text() + "x" if runs.exists() else "x")
        time.sleep(0.5 if len(runs.read_text()) == 3 else 0)
        raise SystemExit(1)
        """
    rig = supervise({"flaky": {"command": python(third_run_lasts), "restart": "on-failure:3"}},
                    backoff=Backoff(initial_s=0.1, reset_after_s=0.3))
    rig.join()
    assert [float(m[1]) for m in rig.out.matches(r"restarting in ([\d.]+) s")] == [0.1, 0.2, 0.1]


def test_a_configuration_error_is_not_restarted_whatever_the_policy(supervise):
    rig = supervise({"misconfigured": {"command": python(f"raise SystemExit({EXIT_CONFIG})"), "restart": "always"}},
                    backoff=Backoff(initial_s=0.05))
    assert rig.join() == {"misconfigured": EXIT_CONFIG}
    assert len(rig.out.matches("started misconfigured")) == 1
    assert rig.out.matches(rf"misconfigured exited with code {EXIT_CONFIG} after .* s: a configuration error "
                           r"\(its reason above\); not restarted: fix it and start misconfigured again")


def test_stop_kills_a_service_that_ignores_sigterm_after_the_grace_period(supervise):
    stubborn = "import signal, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); print('ready'); time.sleep(60)"
    rig = supervise({"stubborn": {"command": python(stubborn)}, "polite": {"command": python(SLEEPER)}},
                    grace_s=0.5)
    rig.out.wait_for(r"stubborn +\| ready")
    rig.out.wait_for(r"polite +\| up")
    started = time.monotonic()
    codes = rig.stop()
    assert 0.5 <= time.monotonic() - started < 2.0
    assert codes == {"stubborn": -signal.SIGKILL, "polite": -signal.SIGTERM}
    assert exit_status(codes) == 1
    assert rig.out.matches(r"stubborn did not stop within 0.5 s: SIGKILL")


def test_a_command_that_cannot_start_is_reported_and_handled_by_its_policy(supervise, tmp_path):
    rig = supervise({"typo": {"command": [str(tmp_path / "no-such-program")], "restart": "on-failure:1"}},
                    backoff=Backoff(initial_s=0.05))
    assert rig.join() == {"typo": 127}
    assert len(rig.out.matches(r"cannot start typo: .*No such file")) == 2
