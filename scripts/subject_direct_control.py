#!/usr/bin/env python3
"""Runs the simulated subject under direct control and prints how its trials go.

Subject -> decoder -> assist (direct control) -> servo -> emulator in lockstep, on the ARAT 7.5 cm
cube scene: a GRASP_LIFT (or TRANSPORT onto the platform) per seed, with a decoder calibrated on the
subject's session. Per trial: the reach's path length over the straight line, the time spent within
5 cm of the cube before it is first held, how far the cube was pushed before it was held, grasp
attempts (closings), drops and releases, and the phase at the end. These are the behaviours the
paper saw under direct control (FACTS.md, "The experiments"): erratic motion and hovering near the
object, pushing it away, several tries to close the hand, drops and early releases.

Usage: python scripts/subject_direct_control.py [--trials 3] [--seconds 30] [--action transport]
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np

from ait import msgs
from ait.bci.calibration import simulate_calibration
from ait.bci.population import SUBJECT_1
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from ait.robot.description import load_description
from ait.robot.kinematics import grasp_pose

SESSION = 3
CUBE = "cube_75mm"
NEAR_M = 0.05
HELD = ("lift", "transport", "hold")  # the subject's phases (their values) while it holds the cube


def trial(seed: int, decoder_path: Path, seconds: float, action: int) -> dict:
    description = load_description()
    rig = RigConfig(services=("emulator", "servo", "assist", "subject", "decoder"), objects_from="none", seed=seed)
    rig = rig.updated({"emulator": {"scene": "arat_cube_75mm", "start_pose": "neutral"},
                       "subject": {"session_seed": SESSION},
                       "decoder": {"decoder_path": str(decoder_path)}}, source="subject_direct_control")
    with compose(rig) as sim:
        subject = sim.service("subject")
        latest = {}
        for channel in ("WAM_STATE", "SIM_TRUTH"):
            sim.tap(channel, lambda channel, data, now: latest.__setitem__(channel, data))
        samples = []  # per bin: phase, hand, cube

        def on_bin(channel, data, now):
            q = np.array(msgs.wam_state_t.decode(latest["WAM_STATE"]).position)
            cube = next(o for o in msgs.sim_truth_t.decode(latest["SIM_TRUTH"]).objects if o.name == CUBE)
            samples.append((subject.state.phase.value, grasp_pose(description, q)[:3, 3], np.array(cube.position)))
        sim.run_for(0.3)
        sim.tap("NEURAL_BINS", on_bin)
        task = msgs.task_t()
        task.action, task.object, task.lift_height = action, CUBE, 0.1
        task.destination = [0.5, -0.5, 0.17]  # over the platform of the ARAT scenes
        sim.publish("TASK", task)
        sim.run_for(seconds)
    phases = [s[0] for s in samples]
    hands = np.array([s[1] for s in samples])
    cubes = np.array([s[2] for s in samples])
    held = next((i for i, p in enumerate(phases) if p in HELD), len(phases))
    changes = list(zip(phases, phases[1:]))
    bin_s = subject.bin_us / 1e6
    first_near = next((i for i in range(held) if np.linalg.norm(hands[i] - cubes[i]) < NEAR_M), held)
    reach_path = np.sum(np.linalg.norm(np.diff(hands[:first_near + 1], axis=0), axis=1))
    return {"seed": seed, "held_after_s": held * bin_s if held < len(phases) else None,
            "path_ratio": reach_path / np.linalg.norm(hands[0] - cubes[0]),
            "near_before_held_s": sum(np.linalg.norm(hands[:held] - cubes[:held], axis=1) < NEAR_M) * bin_s,
            "pushed_m": float(np.linalg.norm(cubes[min(held, len(cubes) - 1)][:2] - cubes[0][:2])),
            "closings": sum(b == "grasp" and a != "grasp" for a, b in changes),
            "drops": sum(a in HELD and b == "reach" for a, b in changes),
            "releases": sum(b == "release" and a != "release" for a, b in changes),
            "final": phases[-1]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--action", choices=("grasp_lift", "transport"), default="grasp_lift")
    args = parser.parse_args()
    action = getattr(msgs.task_t, f"ACTION_{args.action.upper()}")
    with tempfile.TemporaryDirectory() as folder:
        decoder_path = Path(folder) / "subject_1.npz"
        simulate_calibration(SUBJECT_1, np.random.default_rng(SESSION)).step2_decoder.save(decoder_path)
        for seed in range(args.trials):
            r = trial(seed, decoder_path, args.seconds, action)
            held = "never" if r["held_after_s"] is None else f"{r['held_after_s']:.1f} s"
            print(f"seed {r['seed']}: held after {held}; reach path {r['path_ratio']:.2f} x straight; "
                  f"{r['near_before_held_s']:.1f} s within {NEAR_M * 100:g} cm before holding; cube pushed "
                  f"{r['pushed_m'] * 100:.1f} cm; {r['closings']} closing(s), {r['drops']} drop(s), "
                  f"{r['releases']} release(s); ends in {r['final']}")


if __name__ == "__main__":
    main()
