"""Runs compose services as local processes, as ``docker compose up`` runs them as containers.

Each service gets its own process group, so a Ctrl-C in the terminal reaches only the launcher,
which then stops them all, and whatever they started: SIGTERM to every group, a grace period,
SIGKILL for the rest. Their output is merged into one stream, a ``name | `` prefix on every line. A service that
exits is restarted as its ``restart:`` policy says, after a delay that doubles while it keeps
exiting soon after starting; ``on-failure:N`` allows N restarts in the rig's life, as Docker counts
them (on-failure:2 left a container that failed after runs of 11 s exited after two). A service
that ends with ``EXIT_CONFIG`` (a file or setting it cannot start with, which it has named) is not
restarted whatever its policy: the next start would fail alike.
"""

import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from ait.config_error import EXIT_CONFIG
from ait.launcher.compose import ServiceSpec

LAUNCHER_NAME = "rig"
TICK_S = 0.05  # how often exits and due restarts are looked at
CLEAN_EXIT_CODES = (0, -signal.SIGTERM)  # a service ended by the stop's SIGTERM ended well


@dataclass(frozen=True)
class Backoff:
    """The delay before a restart: ``initial_s``, doubling with each exit that follows a run shorter
    than ``reset_after_s``, up to ``cap_s``."""

    initial_s: float = 0.5
    cap_s: float = 10.0
    reset_after_s: float = 10.0

    def delay_s(self, quick_exits: int) -> float:
        return min(self.cap_s, self.initial_s * 2 ** quick_exits)


class PrefixedOutput:
    """One stream for every service, written a whole line at a time."""

    def __init__(self, stream: TextIO, names):
        self._stream = stream
        self._width = max(map(len, names))
        self._lock = threading.Lock()

    def line(self, name: str, text: str) -> None:
        text = text.rstrip("\n")
        with self._lock:
            self._stream.write(f"{name:<{self._width}} | {text}\n")
            self._stream.flush()

    def follow(self, name: str, pipe: TextIO) -> threading.Thread:
        """Copies ``pipe`` line by line until it closes."""
        def copy():
            with pipe:
                for text in pipe:
                    self.line(name, text)
        thread = threading.Thread(target=copy, name=f"output of {name}", daemon=True)
        thread.start()
        return thread


@dataclass
class _Child:
    spec: ServiceSpec
    process: subprocess.Popen | None = None
    output: threading.Thread | None = None
    started_at: float = 0.0
    restart_at: float | None = None  # monotonic time of a pending restart
    restarts: int = 0
    quick_exits: int = 0
    exit_code: int | None = None

    @property
    def running(self) -> bool:
        return self.process is not None and self.process.poll() is None

    @property
    def active(self) -> bool:
        """Has a process not yet reaped, or a restart to come."""
        return self.process is not None or self.restart_at is not None

    def signal_group(self, signum: int) -> None:
        try:
            os.killpg(self.process.pid, signum)
        except ProcessLookupError:
            pass


class Supervisor:
    """Starts ``specs`` in order, keeps them running until :meth:`stop`, or until none is left
    running nor due for a restart, and returns each one's last exit code (negative: the signal that
    ended it). :meth:`stop` may be called from a signal handler or another thread."""

    def __init__(self, specs: list[ServiceSpec], *, cwd: Path | None = None, out: TextIO = sys.stdout,
                 grace_s: float = 5.0, backoff: Backoff = Backoff()):
        self._children = [_Child(spec) for spec in specs]
        self._cwd = cwd
        self._grace_s = grace_s
        self._backoff = backoff
        self._output = PrefixedOutput(out, [LAUNCHER_NAME, *(spec.name for spec in specs)])
        self._stop = threading.Event()

    def stop(self) -> None:
        self._stop.set()

    def run(self) -> dict[str, int]:
        try:
            for child in self._children:
                self._start(child)
            while not self._stop.is_set() and any(child.active for child in self._children):
                for child in self._children:
                    if child.process is not None and not child.running:
                        self._reap(child)
                    if child.restart_at is not None and time.monotonic() >= child.restart_at:
                        self._start(child)
                time.sleep(TICK_S)
        finally:
            self._shutdown()
        codes = {child.spec.name: child.exit_code for child in self._children}
        self._log("exit codes: " + ", ".join(f"{name} {code}" for name, code in codes.items()))
        return codes

    def _start(self, child: _Child) -> None:
        child.restart_at = None
        child.started_at = time.monotonic()
        try:
            child.process = subprocess.Popen(
                _resolve(child.spec.command), cwd=self._cwd, env={**os.environ, **child.spec.environment},
                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                text=True, errors="replace", process_group=0)
        except OSError as exc:
            self._log(f"cannot start {child.spec.name}: {exc}")
            child.process = None
            self._exited(child, 127)
            return
        child.output = self._output.follow(child.spec.name, child.process.stdout)
        self._log(f"started {child.spec.name} (pid {child.process.pid})")

    def _reap(self, child: _Child) -> None:
        child.output.join(timeout=1.0)  # its last lines before the news of its exit
        code = child.process.returncode
        child.process = None
        self._exited(child, code)

    def _exited(self, child: _Child, code: int) -> None:
        child.exit_code = code
        now = time.monotonic()
        ran_s = now - child.started_at
        if ran_s >= self._backoff.reset_after_s:
            child.quick_exits = 0
        news = f"{child.spec.name} {_describe(code)} after {ran_s:.1f} s"
        if code == EXIT_CONFIG:
            self._log(f"{news}: a configuration error (its reason above); not restarted: fix it and start "
                      f"{child.spec.name} again")
            return
        if not child.spec.restart.wants_restart(code, child.restarts):
            self._log(f"{news}; not restarted (restart: {child.spec.restart.policy})")
            return
        delay_s = self._backoff.delay_s(child.quick_exits)
        child.quick_exits += 1
        child.restarts += 1
        child.restart_at = now + delay_s
        self._log(f"{news}; restarting in {delay_s:.1f} s")

    def _shutdown(self) -> None:
        """Stops every service that has a process, including one that exited and was not yet reaped."""
        for child in self._children:
            child.restart_at = None
        alive = [child for child in self._children if child.process is not None]
        if not alive:
            return
        self._log(f"stopping {', '.join(c.spec.name for c in alive)} (SIGTERM, {self._grace_s:g} s grace)")
        for child in alive:
            child.signal_group(signal.SIGTERM)
        deadline = time.monotonic() + self._grace_s
        while any(child.running for child in alive) and time.monotonic() < deadline:
            time.sleep(TICK_S)
        for child in alive:
            if child.running:
                self._log(f"{child.spec.name} did not stop within {self._grace_s:g} s: SIGKILL")
                child.signal_group(signal.SIGKILL)
            child.process.wait()
            child.output.join(timeout=1.0)
            child.exit_code = child.process.returncode
            child.process = None
            self._log(f"{child.spec.name} {_describe(child.exit_code)}")

    def _log(self, text: str) -> None:
        self._output.line(LAUNCHER_NAME, text)


def exit_status(codes: dict[str, int]) -> int:
    """0 when every service ended well, 1 otherwise (a crash, or a SIGKILL after the grace period)."""
    return 0 if all(code in CLEAN_EXIT_CODES for code in codes.values()) else 1


def _resolve(command: tuple[str, ...]) -> list[str]:
    """``ait`` is found beside the launcher's Python when its environment is not on PATH."""
    program, *arguments = command
    if program == "ait" and shutil.which(program) is None:
        program = str(Path(sys.executable).with_name("ait"))
    return [program, *arguments]


def _describe(code: int) -> str:
    if code >= 0:
        return f"exited with code {code}"
    try:
        return f"killed by {signal.Signals(-code).name}"
    except ValueError:  # a real-time signal has no name
        return f"killed by signal {-code}"
