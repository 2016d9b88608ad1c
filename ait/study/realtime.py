"""A study block against the running rig (``ait rig up``) over LCM: the study only listens.

The rig's services are the rig's: assist runs in whatever mode it was started with, so a real-time
block is one mode, named by the user. The experimenter is the ``trials`` service, started here as
its own process with the block's parameters (or, with ``start_trials=False``, by the user, with the
command printed), and the block ends when it has ended its trials.
"""

import shlex
import subprocess
import sys
import time

from ait.runtime.realtime import wall_utime
from ait.runtime.transport import open_lcm
from ait.study.recorder import CHANNEL_REGEX, Recorder, Trial
from ait.study.runner import DEFAULT_TIME_LIMIT_S, SLACK_PER_TRIAL_S, StudyConfig, block_rig, scored


def trials_command(config: StudyConfig, obj: str, mode: str, url: str | None = None) -> list[str]:
    """``ait run trials`` with the block's parameters (on ``url``'s bus, when given)."""
    sets = [f"protocol={config.protocol}", f"object={obj}", f"mode={mode}", f"trials={config.trials}"]
    if config.time_limit_s is not None:
        sets.append(f"time_limit_s={config.time_limit_s:g}")
    return ["ait", "run", "trials", *(arg for item in sets for arg in ("--set", item)),
            *(("--url", url) if url else ())]


def run_realtime_block(config: StudyConfig, obj: str, mode: str, url: str | None = None,
                       start_trials: bool = True, on_progress=None) -> list[tuple[dict, Trial]]:
    """Listens to the rig until the experimenter has ended ``config.trials`` trials (or the time for
    them has passed); ``on_progress(trials ended, wall s)`` about once a second."""
    lc = open_lcm(url)
    recorder = Recorder()
    lc.subscribe(CHANNEL_REGEX, lambda channel, data: recorder.on_message(channel, data, wall_utime()))
    command = trials_command(config, obj, mode, url)
    assist = block_rig(config, obj, mode).params_of("assist")
    print(f"study: the rig's emulator must start at the neutral pose (--set start_pose=neutral) and its assist "
          f"run as `ait run assist --set mode={mode} --set release_area_lower_m={list(assist.release_area_lower_m)} "
          f"--set release_area_upper_m={list(assist.release_area_upper_m)}`; "
          f"{'starting' if start_trials else 'start the experimenter with'}: {shlex.join(command)}", file=sys.stderr)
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
