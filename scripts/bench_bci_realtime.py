#!/usr/bin/env python3
"""Measures NEURAL_BINS and USER_COMMAND in real time: the subject and the decoder as processes.

Runs ``ait run subject`` (or, with ``--bins-from LOG``, the native lcm-logplayer playing recorded
bins at their rate) and ``ait run decoder`` on a private udpm URL, listens for ``--seconds`` and
prints per channel the achieved rate and the jitter of arrival intervals (|interval - period|,
p50/p99/max), then the bin-to-command latency (arrival of a command minus arrival of the bin with
its utime) and the decoder's lost bins. With ``--teleop DEVICE`` it runs ``ait run teleop`` instead
(the keyboard on SDL's dummy video driver, so it runs headless) and measures USER_COMMAND alone.

Usage: python scripts/bench_bci_realtime.py [--seconds 20] [--bins-from LOG | --teleop keyboard]
"""

import argparse
import os
import random
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import lcm
import numpy as np

from ait import msgs
from ait.tools.lcm_install import native_binary

REPO = Path(__file__).resolve().parents[1]
AIT = str(Path(sys.executable).with_name("ait"))
TELEOP_PERIOD_S = 0.02  # teleop's default 50 Hz


def start(command: list[str], url: str) -> subprocess.Popen:
    return subprocess.Popen(command, env={**os.environ, "LCM_DEFAULT_URL": url},
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def listen(url: str, seconds: float, warm_up_s: float) -> dict[str, list[tuple[float, object]]]:
    """(arrival s, message) per channel, after ``warm_up_s`` of the processes starting."""
    heard = {"NEURAL_BINS": [], "USER_COMMAND": [], "HEARTBEAT": []}
    types = {"NEURAL_BINS": msgs.neural_bins_t, "USER_COMMAND": msgs.user_command_t, "HEARTBEAT": msgs.heartbeat_t}
    lc = lcm.LCM(url)
    for channel in heard:
        lc.subscribe(channel, lambda channel, data: heard[channel].append(
            (time.monotonic(), types[channel].decode(data)))).set_queue_capacity(1000)
    begin = time.monotonic() + warm_up_s
    end = begin + seconds
    while (now := time.monotonic()) < end:
        if select.select([lc.fileno()], [], [], min(end - now, 0.01))[0]:
            lc.handle()
    return {channel: [(t, m) for t, m in items if t >= begin] for channel, items in heard.items()}


def interval_figures(arrivals: list[float], period_s: float) -> str:
    if len(arrivals) < 3:
        return "too few messages"
    intervals = np.diff(arrivals)
    jitter_ms = 1e3 * np.abs(intervals - period_s)
    rate = (len(arrivals) - 1) / (arrivals[-1] - arrivals[0])
    return (f"{rate:6.2f} Hz ({1 / period_s:.2f} asked), jitter p50 {np.percentile(jitter_ms, 50):.3f} ms, "
            f"p99 {np.percentile(jitter_ms, 99):.3f} ms, max {jitter_ms.max():.3f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--warm-up-s", type=float, default=4.0, help="left out while the processes start")
    parser.add_argument("--bins-from", type=Path, help="play NEURAL_BINS of this log instead of running the subject")
    parser.add_argument("--teleop", choices=("script", "keyboard"), help="run teleop instead of subject and decoder")
    args = parser.parse_args()

    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    with tempfile.TemporaryDirectory() as folder:
        decoder_path = Path(folder) / "subject_1.npz"
        subprocess.run([sys.executable, str(REPO / "scripts" / "make_decoder.py"), str(decoder_path),
                        "--seed", "0"], check=True, capture_output=True)
        decoder = [AIT, "run", "decoder", "--set", f"decoder_path={decoder_path}"]
        if args.teleop:
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
            commands = [[AIT, "run", "teleop", "--set", f"device={args.teleop}", "--set",
                         f"script_path={REPO / 'teleop' / 'reach_and_grasp.yaml'}"]]
        elif args.bins_from:
            player = [str(native_binary("lcm-logplayer")), f"--lcm-url={url}", "--regexp=NEURAL_BINS",
                      str(args.bins_from)]
            commands = [[*decoder, "--replay"], player]  # the log's bins carry the log's stamps
        else:
            commands = [decoder, [AIT, "run", "subject"]]
        processes = [start(command, url) for command in commands]
        try:
            heard = listen(url, args.seconds, args.warm_up_s)
        finally:
            for process in processes:
                process.send_signal(signal.SIGTERM)
                process.wait(10)

    bins, commands = heard["NEURAL_BINS"], heard["USER_COMMAND"]
    period_s = bins[0][1].bin_width_us / 1e6 if bins else TELEOP_PERIOD_S
    source = (f"teleop {args.teleop}" if args.teleop else
              f"bins from lcm-logplayer {args.bins_from}" if args.bins_from else "bins from ait run subject")
    print(f"{args.seconds:g} s after {args.warm_up_s:g} s of warm-up; {source}; {os.cpu_count()} cores")
    if not args.teleop:
        print(f"NEURAL_BINS   {len(bins):5d}  {interval_figures([t for t, _ in bins], period_s)}")
    print(f"USER_COMMAND  {len(commands):5d}  {interval_figures([t for t, _ in commands], period_s)}")
    bin_arrival = {m.utime: t for t, m in bins}
    latency_ms = 1e3 * np.array([t - bin_arrival[m.utime] for t, m in commands if m.utime in bin_arrival])
    if latency_ms.size:
        print(f"bin -> command latency: p50 {np.percentile(latency_ms, 50):.3f} ms, "
              f"p99 {np.percentile(latency_ms, 99):.3f} ms, max {latency_ms.max():.3f} ms")
    decoder_beats = [m for _, m in heard["HEARTBEAT"] if m.name == "decoder"]
    if decoder_beats:
        figures = dict(zip(decoder_beats[-1].metric_names, decoder_beats[-1].metric_values))
        print(f"decoder: {figures.get('bins_decoded', 0):.0f} bins decoded, {figures.get('bins_lost', 0):.0f} lost, "
              f"{figures.get('bins_refused', 0):.0f} refused, last decode {figures.get('decode_ms', 0):.3f} ms")


if __name__ == "__main__":
    main()
