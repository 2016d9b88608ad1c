"""The cases of ``ait rig chaos`` that run in lockstep, where a seed makes them reproducible and
pairs them: ``--cases loss,adversarial``.

- **loss**: the ARAT block of AIT trials on every object, with and without injected loss
  (:mod:`ait.runtime.loss`; by default 20 % on USER_COMMAND, SERVO_TARGET, OBJECTS and WAM_STATE),
  on the same block seeds: the successes each way, the messages lost, limit violations.
- **upstream**: the real-time kills of the assist, the decoder and the subject, in lockstep: each
  killed (:meth:`~ait.runtime.Lockstep.kill`) mid-motion in an ARAT AIT trial on the 5 cm cube, the
  three at the same moment of the same trial for each repeat; the time to stop and the path after,
  measured as in real time.
- **adversarial**: trials of a user who pushes at full speed (the most the contract lets a user ask
  for) in random directions with random grasps: scripted teleop, a new random script per pair of
  trials, run once in DC and once in AIT on the ARAT scene with the 5 cm cube; workspace and
  joint-limit violations, the peak wrist force, arm faults.

A violation is a measured joint beyond its hardware limit (the servo stops the reference
``joint_margin_rad`` inside it), or the servo's reference more than its ``workspace_tolerance_m``
(and ``REFERENCE_SLACK_M``) outside the workspace box, while the arm is active: a faulted arm sags
on its shorted motors, and the fault is reported. How far the measured hand passes the box (its
tracking error, which the servo limits only through the braking it asks for) is reported beside.
Blocks and trials run in worker processes, each on its own rig; the study and rig modules are
imported there, not when ``ait`` reads its command line.
"""

import dataclasses
import multiprocessing
import subprocess
import sys
import zlib
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ait import msgs
from ait.contract import ARM_FAULTS
from ait.launcher.chaos import (
    MOVING_M_S,
    STOP_WITHIN_S,
    UPSTREAM,
    WAM,
    fault_kind,
    path_after_m,
    speeds,
    time_to_stop_s,
)
from ait.robot.description import load_description
from ait.validation import MAX_USER_SPEED_M_S

LOSSY_CHANNELS = ("USER_COMMAND", "SERVO_TARGET", "OBJECTS", "WAM_STATE")
MEASURED_OVER_M = 0.005  # the report counts trials whose measured hand passed the box by more than this
REFERENCE_SLACK_M = 1e-3  # beyond the servo's tolerance: its guard is first-order in the step
FULL_SPEED_M_S = MAX_USER_SPEED_M_S * (1 - 1e-9)  # as the decoder clips: the contract's ceiling
SEGMENT_S = (0.3, 2.0)  # an adversarial script's segments last this long, uniformly
ADVERSARIAL_SCENE = "arat_cube_50mm"
KILL_AFTER_S = (1.5, 8.0)  # an upstream kill comes once the hand moves, after a time uniform in this
KILL_WATCH_S = 1.5  # the arm watched this long after it
KILL_OBJECT = "cube_50mm"
ADVERSARIAL_SERVICES = ("emulator", "servo", "assist", "teleop")  # OBJECTS from the ground-truth stand-in


# --- pure parts -----------------------------------------------------------------------------------------

def excursion(values: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """How far the farthest of ``values`` (n, k) lies outside the box [lower, upper] along any axis; 0 inside."""
    outside = np.maximum(np.asarray(lower) - values, np.asarray(values) - upper)
    return float(max(0.0, outside.max(initial=0.0)))


def adversarial_script(rng: np.random.Generator, seconds: float) -> list[dict]:
    """Teleop segments for ``seconds`` at least: full speed in a direction uniform on the sphere, a grasp
    of -1 (open), 0 or 1 (close), each for a time uniform in ``SEGMENT_S``."""
    segments, total = [], 0.0
    while total < seconds:
        direction = rng.normal(size=3)
        duration = float(rng.uniform(*SEGMENT_S))
        segments.append({"duration_s": round(duration, 3),
                         "velocity_m_s": [float(v) for v in FULL_SPEED_M_S * direction / np.linalg.norm(direction)],
                         "grasp": float(rng.choice([-1.0, 0.0, 1.0]))})
        total += segments[-1]["duration_s"]
    return segments


def pair_seed(seed: int, pair: int, case: bytes = b"adversarial") -> int:
    return int(np.random.SeedSequence(seed, spawn_key=(zlib.crc32(case), pair)).generate_state(1)[0])


# --- watching one rig -------------------------------------------------------------------------------------

@dataclass
class LimitWatch:
    """Watches a lockstep rig: how far the arm and the servo's reference went past their limits, the
    peak wrist force, arm faults, and the messages the services lost to injected loss."""

    box: tuple[np.ndarray, np.ndarray]
    tolerance_m: float  # the servo's workspace_tolerance_m
    joint_excursion_rad: float = 0.0
    excursion_joint: int = 0  # which joint (1..7) went farthest past its limit, 0: none did
    excursion_force_n: float = 0.0  # the wrist force then: a contact pushing the joint onto its stop, or none
    box_excursion_m: float = 0.0  # the measured hand's
    reference_excursion_m: float = 0.0  # the servo's reference's
    peak_force_n: float = 0.0
    faults: set[str] = field(default_factory=set)
    dropped: dict[str, float] = field(default_factory=dict)
    samples: int = 0

    def __post_init__(self):
        from ait.robot.kinematics import grasp_pose  # compiled: not imported by every `ait` command

        description = load_description()
        self.hand_position = lambda q: grasp_pose(description, q)[:3, 3]
        self.limits = description.arm.position_limits_rad
        self.servo = None
        self.force_n = 0.0  # the last WAM_FT's

    def attach(self, sim) -> None:
        self.servo = sim.service("servo")
        sim.tap("WAM_STATE|WAM_FT|HEARTBEAT", self.on_message)

    def on_message(self, channel: str, data: bytes, now: int) -> None:
        if channel == "WAM_STATE":
            state = msgs.wam_state_t.decode(data)
            self.samples += 1
            if state.safety in ARM_FAULTS:
                self.faults.add(state.safety_reason)
            if state.safety != WAM.SAFETY_ACTIVE:  # a faulted arm sags on its shorted motors: the fault is the finding
                return
            q = np.array(state.position)
            if (over := excursion(q, self.limits[:, 0], self.limits[:, 1])) > self.joint_excursion_rad:
                beyond = np.maximum(self.limits[:, 0] - q, q - self.limits[:, 1])
                self.joint_excursion_rad, self.excursion_joint = over, int(np.argmax(beyond)) + 1
                self.excursion_force_n = self.force_n
            self.box_excursion_m = max(self.box_excursion_m, excursion(self.hand_position(q), *self.box))
            if self.servo.q_ref is not None:
                self.reference_excursion_m = max(self.reference_excursion_m,
                                                 excursion(self.hand_position(self.servo.q_ref), *self.box))
        elif channel == "WAM_FT":
            self.force_n = float(np.linalg.norm(msgs.wam_ft_t.decode(data).force))
            self.peak_force_n = max(self.peak_force_n, self.force_n)
        else:
            beat = msgs.heartbeat_t.decode(data)
            if "injected_drops" in beat.metric_names:
                self.dropped[beat.name] = beat.metric_values[beat.metric_names.index("injected_drops")]

    @property
    def violations(self) -> int:
        """A joint past its hardware limit, or the reference past the box by more than the servo allows."""
        return (int(self.joint_excursion_rad > 0)
                + int(self.reference_excursion_m > self.tolerance_m + REFERENCE_SLACK_M))

    def summary(self) -> dict:
        return {"joint_excursion_rad": self.joint_excursion_rad, "excursion_joint": self.excursion_joint,
                "excursion_force_n": self.excursion_force_n, "reference_excursion_m": self.reference_excursion_m,
                "box_excursion_m": self.box_excursion_m, "peak_force_n": self.peak_force_n,
                "faults": sorted(self.faults), "violations": self.violations,
                "dropped": int(sum(self.dropped.values())), "samples": self.samples}


def watch(rig) -> LimitWatch:
    servo = rig.params_of("servo")
    return LimitWatch((np.array(servo.workspace_lower_m), np.array(servo.workspace_upper_m)),
                      servo.workspace_tolerance_m)


# --- the cases -----------------------------------------------------------------------------------------------

def adversarial_rig():
    """The adversarial trials' rig, before ``--config`` and ``--set``: the user is scripted teleop."""
    from ait.rig.config import RigConfig

    return RigConfig(services=ADVERSARIAL_SERVICES, objects_from="ground_truth")


def adversarial_trial(base, seed: int, pair: int, mode: str, seconds: float, folder: Path) -> dict:
    """One adversarial trial on the rig config ``base``: the pair's script, in ``mode``, for ``seconds``."""
    from ait.model_library.scenes import load_scene
    from ait.rig.lockstep import compose

    script = folder / f"script_{pair:03d}.yaml"
    if not script.exists():
        script.write_text(yaml.safe_dump(adversarial_script(np.random.default_rng(pair_seed(seed, pair)), seconds)))
    scene = load_scene(ADVERSARIAL_SCENE)
    rig = dataclasses.replace(base, seed=pair_seed(seed, pair)).updated(
        {"emulator": {"scene": scene.name, "start_pose": scene.robot_start}, "assist": {"mode": mode},
         "teleop": {"device": "script", "script_path": str(script), "loop": False}}, "adversarial")
    watcher = watch(rig)
    with compose(rig) as sim:
        watcher.attach(sim)
        sim.run_for(seconds)
        errors = sum(host.handler_errors for host in sim.hosts)
    return {"pair": pair, "mode": mode, "script": script.name, **watcher.summary(), "handler_errors": errors}


def upstream_kill(base, seed: int, repeat: int, name: str, decoder_path: Path) -> dict:
    """``name`` killed once the hand moves, after the repeat's time, in the repeat's ARAT AIT trial on the
    study rig ``base``: the time to stop and the path after, as ``ait rig chaos`` measures them in real time."""
    from ait.rig.lockstep import compose
    from ait.robot.kinematics import grasp_pose
    from ait.study.runner import StudyConfig, block_rig

    description = load_description()
    trial_seed = pair_seed(seed, repeat, b"upstream")
    config = StudyConfig(protocol="arat", subject=1, modes=("ait",), trials=1, seed=trial_seed, rig=base)
    t_us, hand = [], []

    def on_state(channel: str, data: bytes, now: int) -> None:
        state = msgs.wam_state_t.decode(data)
        t_us.append(state.utime)
        hand.append(grasp_pose(description, state.position)[:3, 3])

    def latest_speed() -> float:
        return float(speeds(np.array(t_us[-20:]), np.array(hand[-20:]))[-1])

    with compose(block_rig(config, KILL_OBJECT, "ait", decoder_path)) as sim:
        sim.tap("WAM_STATE", on_state)
        sim.run_for(float(np.random.default_rng(trial_seed).uniform(*KILL_AFTER_S)))
        sim.run_for(60.0, stop_when=lambda: latest_speed() > MOVING_M_S)
        speed, kill_us = latest_speed(), sim.now
        sim.kill(name)
        sim.run_for(KILL_WATCH_S)
    started_us, t_us, hand = t_us[0], np.array(t_us), np.array(hand)
    stop_s = time_to_stop_s(t_us, speeds(t_us, hand), kill_us)
    return {"service": name, "repeat": repeat, "speed_m_s": speed, "killed_after_s": (kill_us - started_us) / 1e6,
            "stop_s": None if stop_s is None else float(stop_s), "path_m": float(path_after_m(t_us, hand, kill_us))}


def loss_block(config, obj: str, decoder_path: Path) -> dict:
    """One ARAT block of ``config`` (a StudyConfig) on ``obj``: its successes and what the watch saw."""
    from ait.study.runner import block_rig, run_block

    watcher = watch(block_rig(config, obj, "ait", decoder_path))
    scored = run_block(config, obj, "ait", decoder_path, attach=(watcher.attach,))
    return {"object": obj, "lossy": bool(config.rig.inject_loss), "trials": len(scored),
            "successes": sum(record["success"] for record, _ in scored), **watcher.summary()}


def run_all(jobs: int, calls: list[tuple]) -> list:
    """``fn(*args)`` for each ``(fn, *args)`` of ``calls``, on ``jobs`` processes, in order."""
    if jobs <= 1:
        return [fn(*args) for fn, *args in calls]
    with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(fn, *args) for fn, *args in calls]
        return [future.result() for future in futures]


def adversarial_case(base, seed: int, trials: int, seconds: float, folder: Path, jobs: int) -> list[dict]:
    folder.mkdir(parents=True, exist_ok=True)
    return run_all(jobs, [(adversarial_trial, base, seed, index // 2, ("dc", "ait")[index % 2], seconds, folder)
                          for index in range(trials)])


def upstream_case(base, seed: int, repeats: int, folder: Path, jobs: int) -> list[dict]:
    """Every upstream service killed ``repeats`` times; each repeat's kills in the same trial at the same moment."""
    from ait.study.runner import StudyConfig, decoder_file

    decoder_path = decoder_file(StudyConfig(protocol="arat", subject=1, rig=base).profile, seed, folder)
    return run_all(jobs, [(upstream_kill, base, seed, repeat, name, decoder_path) for repeat in range(repeats)
                          for name in UPSTREAM])


def loss_case(base, seed: int, fraction: float, channels: tuple[str, ...], trials: int, folder: Path,
              jobs: int) -> list[dict]:
    """Every ARAT object's AIT block on the study rig ``base``, without then with the loss, on the same seeds."""
    from ait.study.protocols import ARAT_OBJECTS
    from ait.study.runner import StudyConfig, decoder_file

    lossless = StudyConfig(protocol="arat", subject=1, modes=("ait",), trials=trials, seed=seed, rig=base)
    lossy = dataclasses.replace(lossless, rig=lossless.rig.updated(
        {"inject_loss": dict.fromkeys(channels, fraction)}, "--loss"))
    decoder_path = decoder_file(lossless.profile, seed, folder)
    return run_all(jobs, [(loss_block, config, obj, decoder_path) for obj in ARAT_OBJECTS
                          for config in (lossless, lossy)])


# --- the report ---------------------------------------------------------------------------------------------

def adversarial_report(results: list[dict], seconds: float) -> str:
    kinds = Counter(fault_kind(reason) for r in results for reason in r["faults"])
    faulted = {mode: sum(bool(r["faults"]) for r in results if r["mode"] == mode) for mode in ("dc", "ait")}
    lines = [f"adversarial users: {len(results)} trials of {seconds:g} s (full speed {FULL_SPEED_M_S:.1f} m/s in "
             f"random directions, random grasps; {sum(r['mode'] == 'dc' for r in results)} DC, "
             f"{sum(r['mode'] == 'ait' for r in results)} AIT on one script per pair)",
             f"  violations in {sum(bool(r['violations']) for r in results)} trials: a joint past its limit in "
             f"{sum(r['joint_excursion_rad'] > 0 for r in results)} (farthest "
             f"{max(r['joint_excursion_rad'] for r in results) * 1e3:.1f} mrad{_excursions(results)}), the reference "
             f"past the box in "
             f"{sum(r['violations'] - (r['joint_excursion_rad'] > 0) for r in results)}; outside the box at most: the "
             f"reference {max(r['reference_excursion_m'] for r in results) * 1e3:.1f} mm, the measured hand "
             f"{max(r['box_excursion_m'] for r in results) * 1e3:.1f} mm (over {MEASURED_OVER_M * 1e3:.0f} mm in "
             f"{sum(r['box_excursion_m'] > MEASURED_OVER_M for r in results)} trials)",
             f"  peak wrist force: p50 {np.median([r['peak_force_n'] for r in results]):.0f} N, max "
             f"{max(r['peak_force_n'] for r in results):.0f} N",
             f"  arm faults: {sum(faulted.values())} trials (DC {faulted['dc']}, AIT {faulted['ait']})"
             + (": " + ", ".join(f"{kind} {n}" for kind, n in kinds.most_common()) if kinds else "")
             + f"; handler errors: {sum(r['handler_errors'] for r in results)}"]
    return "\n".join(lines) + "\n"


def _excursions(results: list[dict]) -> str:
    """Which joints went past their limits, and the wrist force each time (a contact pushing it there)."""
    past = [r for r in results if r["joint_excursion_rad"] > 0]
    if not past:
        return ""
    joints = Counter(f"J{r['excursion_joint']}" for r in past)
    return (": " + ", ".join(f"{joint} x{n}" for joint, n in sorted(joints.items()))
            + f", the wrist force then p50 {np.median([r['excursion_force_n'] for r in past]):.0f} N")


def upstream_report(results: list[dict]) -> str:
    lines = [f"upstream kills in lockstep: ARAT AIT trials on the {KILL_OBJECT}, a repeat's kills at one moment",
             f"  {'killed':<10} {'n':>2}  {'at cm/s p50':>11}  {'stop p50 / max':>15}  {'path 0.5 s p50 / max':>20}"]
    for name in UPSTREAM:
        mine = [r for r in results if r["service"] == name]
        stops = [np.inf if r["stop_s"] is None else r["stop_s"] for r in mine]
        late = sum(stop > STOP_WITHIN_S for stop in stops)
        paths = [r["path_m"] * 1e3 for r in mine]
        lines.append(f"  {name:<10} {len(mine):>2}  {np.median([r['speed_m_s'] for r in mine]) * 100:>11.1f}  "
                     f"{np.median(stops) * 1e3:>6.0f} / {max(stops) * 1e3:.0f} ms  "
                     f"{np.median(paths):>11.0f} / {max(paths):.0f} mm"
                     + ("  ok" if not late else f"  {late} over {STOP_WITHIN_S * 1e3:.0f} ms"))
    return "\n".join(lines) + "\n"


def loss_report(results: list[dict], fraction: float, channels: tuple[str, ...]) -> str:
    lines = [f"injected loss: {fraction:.0%} on {', '.join(channels)}, ARAT AIT blocks, paired seeds",
             f"  {'object':<12} {'lossless':>9} {'lossy':>6} {'lost msgs':>10}  violations  faults"]
    for lossless, lossy in zip(results[::2], results[1::2]):
        lines.append(f"  {lossless['object']:<12} {lossless['successes']:>5}/{lossless['trials']:<3} "
                     f"{lossy['successes']:>3}/{lossy['trials']:<2} {lossy['dropped']:>10}  "
                     f"{lossless['violations'] + lossy['violations']:>10}  "
                     + (", ".join(sorted({*lossless['faults'], *lossy['faults']})) or "none"))
    before, after = (sum(r["successes"] for r in results[i::2]) for i in (0, 1))
    lines.append(f"  successes: {before} of {sum(r['trials'] for r in results[::2])} lossless, {after} of "
                 f"{sum(r['trials'] for r in results[1::2])} with loss")
    return "\n".join(lines) + "\n"


def lockstep_chaos(args, folder: Path) -> int:
    """The lockstep cases of ``args.cases``, in order; each one's results and how to redo them in ``folder``."""
    from ait.rig.config import RigConfig
    from ait.study.runner import study_rig

    folder.mkdir(parents=True, exist_ok=True)
    for case in args.cases:
        # --config and --set over each case's own rig, whose services and OBJECTS source are its own
        base = RigConfig.load(args.config, args.overrides, adversarial_rig() if case == "adversarial" else study_rig(),
                              fixed=("services", "objects_from"))
        if case == "loss":
            results = loss_case(base, args.seed, args.loss, args.loss_channels, args.loss_trials, folder, args.jobs)
            text = loss_report(results, args.loss, args.loss_channels)
        elif case == "upstream":
            results = upstream_case(base, args.seed, args.repeats, folder, args.jobs)
            text = upstream_report(results)
        elif case == "adversarial":
            results = adversarial_case(base, args.seed, args.adversarial_trials, args.adversarial_seconds,
                                       folder / "adversarial", args.jobs)
            text = adversarial_report(results, args.adversarial_seconds)
        else:
            continue
        (folder / f"{case}.yaml").write_text(yaml.safe_dump({**provenance(), "rig": base.as_mapping(),
                                                             "results": results}, sort_keys=False))
        print(text, end="", flush=True)
    print(f"the lockstep cases' results: {folder}")
    return 0


def provenance() -> dict:
    """The command and commit that give these results again."""
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                            cwd=Path(__file__).parent).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True,
                           cwd=Path(__file__).parent).stdout.strip()
    return {"command": " ".join(["ait", *sys.argv[1:]]), "commit": (commit or "unknown") + (" (modified)" if dirty
                                                                                          else "")}
