"""A study in lockstep: per object and mode, one run of the real services for all of its trials.

Each block composes the emulator (the protocol's scene), the servo, assist (the block's mode, the
protocol's release area), OBJECTS from ``sim_objects`` (the ground-truth stand-in) or the camera and
perception (``vision``), the subject (its profile, session ``seed``), the decoder (calibrated on that
session) and the experimenter (the ``trials`` service), and runs until the experimenter has ended
``trials`` trials. The study records the trials from the bus (:mod:`.recorder`) and scores them
(:mod:`.records`); it publishes nothing.

Seeds: ``seed`` is the session (the subject's recording day, the decoder's calibration) and, with the
protocol, object and mode, each block's lockstep seed, so a study is the same record for record for a
seed, and one block does not change when another is added.
"""

import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ait.bci.calibration import simulate_calibration
from ait.bci.population import PROFILES, SubjectProfile
from ait.model_library.scenes import load_scene
from ait.runtime import Lockstep
from ait.runtime.params import build_params
from ait.study.protocols import PROTOCOLS, release_area_m
from ait.study.recorder import CHANNEL_REGEX, Recorder, Trial
from ait.study.records import trial_record
from services import load
from services.assist.params import AssistParams
from services.decoder.service import DecoderParams
from services.emulator.service import EmulatorParams
from services.servo.params import ServoParams
from services.subject.service import SubjectParams

DEFAULT_TIME_LIMIT_S = 120.0  # the paper's two minutes, when the experimenter's own is unknown
SLACK_PER_TRIAL_S = 30.0  # for resets between trials: past this the study stops waiting
CHUNK_S = 1.0  # virtual seconds between progress reports

# (protocol, object, mode, trials, time_limit_s or None) -> the experimenter's class and params
Experimenter = Callable[[str, str, str, int, float | None], tuple[type, object]]


@dataclass(frozen=True)
class StudyConfig:
    protocol: str
    subject: int  # 1 or 2: the profile subject_1 or subject_2
    modes: tuple[str, ...] = ("ait", "dc")
    trials: int = 3  # per object and mode
    seed: int = 0
    objects: tuple[str, ...] = ()  # scene instance names; empty: the protocol's
    vision: bool = False
    time_limit_s: float | None = None  # None: the experimenter's default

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


def trials_service(protocol: str, obj: str, mode: str, trials: int, time_limit_s: float | None):
    """The registered ``trials`` service with the block's parameters."""
    try:
        service_cls = load("trials")
    except KeyError:
        raise RuntimeError("the trials service is not registered in services (issue 8); "
                           "this checkout cannot run a study yet") from None
    section = {"protocol": protocol, "object": obj, "mode": mode, "trials": trials}
    if time_limit_s is not None:
        section["time_limit_s"] = time_limit_s
    return service_cls, build_params(service_cls.Params, section, source="study")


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


def assist_params(protocol: str, obj: str, mode: str) -> AssistParams:
    """The block's mode, and the release area over the protocol's platform (ARAT)."""
    lower, upper = release_area_m(PROTOCOLS[protocol], obj)
    return AssistParams(mode=mode, release_area_lower_m=lower, release_area_upper_m=upper)


def compose(sim: Lockstep, config: StudyConfig, obj: str, mode: str, decoder_path: Path,
            experimenter: Experimenter):
    """Adds the block's services to ``sim``; returns the experimenter's params."""
    scene = load_scene(PROTOCOLS[config.protocol].scene(obj))
    sim.add(load("emulator"), EmulatorParams(scene=scene.name, start_pose=scene.robot_start))
    sim.add(load("servo"), ServoParams())
    sim.add(load("assist"), assist_params(config.protocol, obj, mode))
    if config.vision:
        sim.add(load("camera"))
        sim.add(load("perception"))
    else:
        sim.add(load("sim_objects"))
    profile = config.profile
    sim.add(load("subject"), SubjectParams(profile=profile.name, session_seed=config.seed))
    sim.add(load("decoder"), DecoderParams(decoder_path=str(decoder_path), expected_channels=profile.n_channels))
    service_cls, params = experimenter(config.protocol, obj, mode, config.trials, config.time_limit_s)
    sim.add(service_cls, params)
    return params


def run_block(config: StudyConfig, obj: str, mode: str, decoder_path: Path,
              experimenter: Experimenter = trials_service,
              on_progress: Callable[[int, float], None] | None = None) -> list[tuple[dict, Trial]]:
    """One object in one mode: every trial's record and path. ``on_progress(trials ended, virtual s)``
    after each virtual second."""
    recorder = Recorder()
    seed = block_seed(config.seed, config.protocol, obj, mode)
    with Lockstep(seed=seed) as sim:
        sim.tap(CHANNEL_REGEX, recorder.on_message)
        params = compose(sim, config, obj, mode, decoder_path, experimenter)
        limit_s = config.time_limit_s or getattr(params, "time_limit_s", DEFAULT_TIME_LIMIT_S)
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


def run_study(config: StudyConfig, decoder_folder: Path, experimenter: Experimenter = trials_service,
              on_progress: Callable[[int, str], None] | None = None, decoder_path: Path | None = None) -> StudyResult:
    """Every object in every mode, in that order; ``on_progress(trials ended so far, note)``."""
    decoder_path = decoder_path or decoder_file(config.profile, config.seed, decoder_folder)
    result = StudyResult()
    for obj in config.object_names:
        for mode in config.modes:
            before = len(result.records)

            def report(ended: int, virtual_s: float, obj=obj, mode=mode, before=before) -> None:
                if on_progress:
                    on_progress(before + ended, f"{obj} {mode} {virtual_s:.0f} s virtual")

            for record, trial in run_block(config, obj, mode, decoder_path, experimenter, report):
                result.records.append(record)
                result.trials.append(trial)
    return result
