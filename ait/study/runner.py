"""A study in lockstep: per object and mode, one run of the real services for all of its trials.

Each block is the study's rig config (:func:`study_rig`, or the one ``ait study --config`` gives)
with the block's parameters over it: the emulator's scene (the protocol's), assist's mode and
release area, the subject's profile and session ``seed``, the decoder calibrated on that session,
and the experimenter's protocol, object and trials. OBJECTS come from ``sim_objects`` (the
ground-truth stand-in) or the camera and perception (``objects_from: vision``). The block runs until
the experimenter has ended its trials; the study records them from the bus (:mod:`.recorder`) and
scores them (:mod:`.records`); it publishes nothing.

Seeds: ``seed`` is the session (the subject's recording day, the decoder's calibration) and, with the
protocol, object and mode, each block's lockstep seed, so a study is the same record for record for a
seed, and one block does not change when another is added.
"""

import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ait.bci.calibration import simulate_calibration
from ait.bci.population import PROFILES, SubjectProfile
from ait.model_library.scenes import load_scene
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose
from ait.runtime.lockstep import Lockstep
from ait.runtime.params import ParamError
from ait.study.protocols import PROTOCOLS, release_area_m
from ait.study.recorder import CHANNEL_REGEX, Recorder, Trial
from ait.study.records import trial_record
from services import load

DEFAULT_TIME_LIMIT_S = 120.0  # the paper's two minutes, when the experimenter's own is unknown
SLACK_PER_TRIAL_S = 30.0  # for resets between trials: past this the study stops waiting
CHUNK_S = 1.0  # virtual seconds between progress reports
STUDY_SERVICES = ("emulator", "servo", "assist", "subject", "decoder")  # and an experimenter


def study_rig(experimenter: str = "trials") -> RigConfig:
    """The rig of every block, before the block's parameters: OBJECTS from the ground-truth stand-in."""
    return RigConfig(services=(*STUDY_SERVICES, experimenter), objects_from="ground_truth")


@dataclass(frozen=True)
class StudyConfig:
    protocol: str
    subject: int  # 1 or 2: the profile subject_1 or subject_2
    modes: tuple[str, ...] = ("ait", "dc")
    trials: int = 3  # per object and mode
    seed: int = 0
    objects: tuple[str, ...] = ()  # scene instance names; empty: the protocol's
    time_limit_s: float | None = None  # None: the experimenter's default
    rig: RigConfig = field(default_factory=study_rig)  # every block's services and their parameters
    experimenter: str = "trials"  # the service of the rig that runs the trials and reports TRIAL_EVENT

    def __post_init__(self):
        if missing := [name for name in (*STUDY_SERVICES, self.experimenter) if name not in self.rig.names]:
            raise ParamError(f"a study runs {', '.join((*STUDY_SERVICES, self.experimenter))}; the rig lacks "
                             f"{', '.join(missing)}", "services")

    @property
    def profile(self) -> SubjectProfile:
        return next(profile for profile in PROFILES if profile.name == f"subject_{self.subject}")

    @property
    def object_names(self) -> tuple[str, ...]:
        return self.objects or PROTOCOLS[self.protocol].objects


@dataclass
class StudyResult:
    records: list[dict] = field(default_factory=list)
    trials: list[Trial] = field(default_factory=list)  # beside its record, index for index


def decoder_file(profile: SubjectProfile, seed: int, folder: Path) -> Path:
    """The decoder calibrated for the subject on session ``seed`` (the quick two-step calibration of
    ``scripts/make_decoder.py``), made on first use and reused after."""
    path = folder / f"decoder_{profile.name}_seed{seed}.npz"
    if not path.exists():
        folder.mkdir(parents=True, exist_ok=True)
        simulate_calibration(profile, np.random.default_rng(seed)).step2_decoder.save(path)
    return path


def block_seed(seed: int, protocol: str, obj: str, mode: str) -> int:
    """The lockstep seed of one block, independent of the study's other blocks."""
    key = zlib.crc32(f"{protocol}/{obj}/{mode}".encode())
    return int(np.random.SeedSequence(seed, spawn_key=(key,)).generate_state(1)[0])


def block_rig(config: StudyConfig, obj: str, mode: str, decoder_path: Path | None = None) -> RigConfig:
    """The study's rig with one block's parameters: the protocol's scene and release area, the
    mode, the subject's session and (``decoder_path``) its decoder, the experimenter's trials."""
    protocol, profile = PROTOCOLS[config.protocol], config.profile
    scene = load_scene(protocol.scene(obj))
    lower, upper = release_area_m(protocol, obj)
    trials = {"protocol": config.protocol, "object": obj, "mode": mode, "trials": config.trials}
    if config.time_limit_s is not None:
        trials["time_limit_s"] = config.time_limit_s
    values = {"seed": block_seed(config.seed, config.protocol, obj, mode),
              "emulator": {"scene": scene.name, "start_pose": scene.robot_start},
              "assist": {"mode": mode, "release_area_lower_m": lower, "release_area_upper_m": upper},
              "subject": {"profile": profile.name, "session_seed": config.seed},
              load(config.experimenter).name: trials}
    if decoder_path is not None:
        values["decoder"] = {"decoder_path": str(decoder_path), "expected_channels": profile.n_channels}
    return config.rig.updated(values, "study")


def run_block(config: StudyConfig, obj: str, mode: str, decoder_path: Path,
              on_progress: Callable[[int, float], None] | None = None,
              attach: Sequence[Callable[[Lockstep], None]] = ()) -> list[tuple[dict, Trial]]:
    """One object in one mode: every trial's record and path. ``on_progress(trials ended, virtual s)``
    after each virtual second; each of ``attach`` is called with the block's rig before it starts
    (a watch that taps it or looks inside)."""
    recorder = Recorder()
    rig = block_rig(config, obj, mode, decoder_path)
    experimenter = rig.params_of(load(config.experimenter).name)
    limit_s = config.time_limit_s or getattr(experimenter, "time_limit_s", DEFAULT_TIME_LIMIT_S)
    with compose(rig) as sim:
        sim.tap(CHANNEL_REGEX, recorder.on_message)
        for watcher in attach:
            watcher(sim)
        end = sim.now + round(config.trials * (limit_s + SLACK_PER_TRIAL_S) * 1e6)
        start = sim.now

        def done() -> bool:
            return recorder.ended >= config.trials

        while sim.now < end and not done():
            sim.run_until(min(end, sim.now + round(CHUNK_S * 1e6)), stop_when=done)
            if on_progress:
                on_progress(recorder.ended, (sim.now - start) / 1e6)
    return scored(config, obj, mode, recorder)


def scored(config: StudyConfig, obj: str, mode: str, recorder: Recorder) -> list[tuple[dict, Trial]]:
    """The block's first ``trials`` trials as records, each beside its trial."""
    return [(trial_record(trial.events, trial.t_s, trial.position_m, protocol=config.protocol,
                          subject=config.subject, mode=mode, object=obj, trial=index, seed=config.seed), trial)
            for index, trial in enumerate(recorder.trials()[:config.trials])]


def run_study(config: StudyConfig, decoder_folder: Path, on_progress: Callable[[int, str], None] | None = None,
              decoder_path: Path | None = None) -> StudyResult:
    """Every object in every mode, in that order; ``on_progress(trials ended so far, note)``."""
    decoder_path = decoder_path or decoder_file(config.profile, config.seed, decoder_folder)
    return run_blocks(config, lambda obj, mode, report: run_block(config, obj, mode, decoder_path, report),
                      on_progress, lambda virtual_s: f"{virtual_s:.0f} s virtual")


Block = Callable[[str, str, Callable[[int, float], None]], list[tuple[dict, Trial]]]


def run_blocks(config: StudyConfig, block: Block, on_progress: Callable[[int, str], None] | None,
               clock: Callable[[float], str]) -> StudyResult:
    """``block(obj, mode, report)`` for every object in every mode, in that order, into one result;
    ``on_progress(trials ended so far, note)`` as each block reports ``(trials ended, s)``, the
    seconds told by ``clock``."""
    result = StudyResult()
    for obj in config.object_names:
        for mode in config.modes:
            before = len(result.records)

            def report(ended: int, seconds: float, obj=obj, mode=mode, before=before) -> None:
                if on_progress:
                    on_progress(before + ended, f"{obj} {mode} {clock(seconds)}")

            for record, trial in block(obj, mode, report):
                result.records.append(record)
                result.trials.append(trial)
    return result
