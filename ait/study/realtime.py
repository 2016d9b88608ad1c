"""A study block in real time, over LCM: against the running rig (``ait rig up``), where the study
only listens, or on a rig started for the block.

A running rig's services are the rig's: assist runs in whatever mode it was started with, so such a
block is one mode, named by the user. The experimenter is the ``trials`` service, started here as
its own process with the block's parameters (or, with ``start_trials=False``, by the user, with the
command printed), and the block ends when it has ended its trials.

A started rig is the block's lockstep rig (:func:`~ait.study.runner.block_rig`: its seed, scene,
mode, subject and decoder) run by ``ait rig up`` on a bus of its own, every service a process on the
wall clock; it is stopped when the block has ended. The same study in lockstep and on started rigs
is the same blocks, seeds and decoder: what differs is only real time.
"""

import os
import random
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ait.runtime.realtime import wall_utime
from ait.runtime.transport import open_lcm
from ait.study.recorder import CHANNEL_REGEX, Recorder, Trial
from ait.study.runner import (
    DEFAULT_TIME_LIMIT_S,
    SLACK_PER_TRIAL_S,
    StudyConfig,
    StudyResult,
    block_rig,
    run_blocks,
    scored,
)
from ait.tools.health import wait_until_running
from services import load

START_TIMEOUT_S = 120.0  # the first start of perception builds its template cache


def trials_command(config: StudyConfig, obj: str, mode: str, url: str | None = None,
                   rig_config: Path | None = None) -> list[str]:
    """``ait run trials`` with the block's parameters (on ``url``'s bus, and with the block's rig
    config, when given)."""
    sets = [f"protocol={config.protocol}", f"object={obj}", f"mode={mode}", f"trials={config.trials}"]
    if config.time_limit_s is not None:
        sets.append(f"time_limit_s={config.time_limit_s:g}")
    return ["ait", "run", "trials", *(arg for item in sets for arg in ("--set", item)),
            *(("--url", url) if url else ()), *(("--config", str(rig_config)) if rig_config else ())]


def run_started_study(config: StudyConfig, decoder_path: Path, compose_path: Path, output: Path,
                      on_progress=None) -> StudyResult:
    """Every block of the study, in real time, each on a rig started for it, in lockstep's order;
    the rigs' output goes to ``output``. ``on_progress(trials ended, note)`` about once a second."""
    return run_blocks(config, lambda obj, mode, report: run_started_block(
        config, obj, mode, decoder_path, compose_path, output, report), on_progress, lambda wall_s: "real time")


def run_started_block(config: StudyConfig, obj: str, mode: str, decoder_path: Path, compose_path: Path,
                      output: Path, on_progress=None) -> list[tuple[dict, Trial]]:
    """One block on its lockstep rig, started by ``ait rig up`` (without the logger) on a bus of its
    own, once every service is running; the rig is stopped after it."""
    compose_path, decoder_path = compose_path.resolve(), decoder_path.resolve()  # the rig runs in compose's folder
    rig = block_rig(config, obj, mode, decoder_path)
    experimenter = load(config.experimenter).name
    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    with tempfile.TemporaryDirectory(prefix="ait-study-") as folder:
        rig_config = Path(folder) / "rig.yaml"
        rig_config.write_text(rig.to_yaml())
        with open(output, "a") as rig_output:
            print(f"--- {obj} {mode}: rig on {url}", file=rig_output, flush=True)
            launcher = subprocess.Popen(
                [sys.executable, "-m", "ait.cli", "rig", "up", "--file", str(compose_path), "--config",
                 str(rig_config), "--except", f"logger,{experimenter}"],
                cwd=compose_path.parent, stdout=rig_output, stderr=subprocess.STDOUT, start_new_session=True,
                env={**os.environ, "LCM_DEFAULT_URL": url})
            try:
                wait_until_running(set(rig.names) - {experimenter}, START_TIMEOUT_S, url,
                                   alive=lambda: launcher.poll() is None)
                return run_realtime_block(config, obj, mode, url, on_progress=on_progress, rig_config=rig_config)
            finally:
                if launcher.poll() is None:
                    os.killpg(launcher.pid, signal.SIGINT)
                launcher.wait(timeout=60)


def run_realtime_block(config: StudyConfig, obj: str, mode: str, url: str | None = None,
                       start_trials: bool = True, on_progress=None,
                       rig_config: Path | None = None) -> list[tuple[dict, Trial]]:
    """Listens to the rig until the experimenter has ended ``config.trials`` trials (or the time for
    them has passed); ``on_progress(trials ended, wall s)`` about once a second. The experimenter
    takes ``rig_config`` (a started rig's) when given."""
    lc = open_lcm(url)
    recorder = Recorder()
    lc.subscribe(CHANNEL_REGEX, lambda channel, data: recorder.on_message(channel, data, wall_utime()))
    command = trials_command(config, obj, mode, url, rig_config)
    if rig_config is None:
        assist = block_rig(config, obj, mode).params_of("assist")
        print(f"study: the rig's emulator must start at the neutral pose (--set start_pose=neutral) and its "
              f"assist run as `ait run assist --set mode={mode} --set release_area_lower_m="
              f"{list(assist.release_area_lower_m)} --set release_area_upper_m={list(assist.release_area_upper_m)}`; "
              f"{'starting' if start_trials else 'start the experimenter with'}: {shlex.join(command)}",
              file=sys.stderr)
    # the same command through this interpreter, so the experimenter runs in this environment
    experimenter = subprocess.Popen([sys.executable, "-m", "ait.cli", *command[1:]]) if start_trials else None
    started = time.monotonic()
    deadline = started + config.trials * ((config.time_limit_s or DEFAULT_TIME_LIMIT_S) + SLACK_PER_TRIAL_S)
    try:
        while recorder.ended < config.trials and time.monotonic() < deadline:
            lc.handle_timeout(1000)
            if experimenter is not None and experimenter.poll() not in (None, 0):
                raise RuntimeError(f"the trials service exited with {experimenter.returncode}")
            if on_progress:
                on_progress(recorder.ended, time.monotonic() - started)
    finally:
        if experimenter is not None and experimenter.poll() is None:
            experimenter.terminate()
            experimenter.wait(timeout=10)
    return scored(config, obj, mode, recorder)
