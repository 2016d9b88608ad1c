"""The two-step calibration on the simulated rig: every block a lockstep run of the real services.

Each block runs the emulator, the servo, the subject (on the session being calibrated) and the
calibration experimenter (the ``calibration`` service); step 2 adds the decoder service, loading the
step-1 decoder from its file as it would on the rig. Between blocks the arm starts again from the neutral
pose, as after a pause in a session. The fits and scores are :mod:`ait.bci.calibration`'s: step 1 on
the observation block, step 2 on the assisted blocks pooled, both against the ideal velocities, and
both decoders scored on the same counts of a held-out block.

Seeds: ``seed`` is the recording day (the subject's ``session_seed``) and, through a seed sequence,
each block's lockstep seed (targets, motor noise, counts), so one seed gives the same decoder bit
for bit.
"""

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ait.bci.calibration import ASSISTANCE_SCHEDULE, Report, decoded_by, fit_step, report, smoothed_hz
from ait.bci.ole import OleDecoder
from ait.bci.population import SubjectProfile
from ait.rig.config import RigConfig
from ait.rig.lockstep import compose

AXES = ("vx", "vy", "vz", "grasp")
SERVICES = ("emulator", "servo", "subject", "calibration")  # and the decoder in step 2


def calibration_rig() -> RigConfig:
    """Every block's services, before the block's own parameters."""
    return RigConfig(services=SERVICES, objects_from="none")


@dataclass(frozen=True)
class Session:
    """How many targets each block has and how the assistance comes down."""

    step1_targets: int = 16  # out trials of the observation block (each with one back)
    step2_targets: int = 8  # out trials per assisted block
    held_out_targets: int = 12
    schedule: tuple[float, ...] = ASSISTANCE_SCHEDULE
    # step 1: a watcher follows the motion it sees, a visual delay late, so each bin's rates are
    # fitted to the ideal velocity this long before it (fitting them unshifted halves r on vz)
    observation_lag_s: float = 0.2
    # every block's rig and the parameters of its services (the calibration experimenter's too)
    rig: RigConfig = field(default_factory=calibration_rig)


@dataclass(frozen=True)
class Block:
    mode: str
    attenuation: float
    bins: int
    seconds: float  # virtual
    trials: int
    arrived: int
    timed_out: int


@dataclass(frozen=True, eq=False)
class RigCalibration:
    step1: Report
    step2: Report
    step1_decoder: OleDecoder
    step2_decoder: OleDecoder
    blocks: list[Block]


def calibrate_on_rig(profile: SubjectProfile, seed: int, step1_path: Path,
                     session: Session | None = None) -> RigCalibration:
    """Both steps and the held-out block; the step-1 decoder is written to ``step1_path`` for step 2's
    decoder service to load."""
    session = session or Session()
    block_seeds = iter(np.random.SeedSequence(seed).generate_state(2 + len(session.schedule)).tolist())
    blocks: list[Block] = []

    def run(mode: str, n_targets: int, attenuation: float = 0.0, decoder_path: Path | None = None):
        values = {"mode": mode, "n_targets": n_targets, "attenuation": attenuation}
        counts, ideal, block = run_block(profile, seed, next(block_seeds), values, decoder_path, rig=session.rig)
        blocks.append(block)
        return counts, ideal

    step1 = fit_blocks(profile, [run("watch", session.step1_targets)], session.observation_lag_s)
    step1.save(step1_path)
    step2 = fit_blocks(profile, [run("assist", session.step2_targets, attenuation, step1_path)
                                 for attenuation in session.schedule])
    counts, ideal = run("held_out", session.held_out_targets)
    return RigCalibration(report(decoded_by(step1, counts), ideal), report(decoded_by(step2, counts), ideal),
                          step1, step2, blocks)


def run_block(profile: SubjectProfile, session_seed: int, lockstep_seed: int, block: Mapping,
              decoder_path: Path | None = None, record: Path | None = None,
              rig: RigConfig | None = None) -> tuple[np.ndarray, np.ndarray, Block]:
    """One block in lockstep until its last trial is done: (T, N) counts, (T, 4) ideal velocities.
    ``block``: the calibration experimenter's parameters (mode, n_targets, ...); ``record``: an
    .lcmlog of everything on the bus; ``rig``: the block's rig (default :func:`calibration_rig`)."""
    rig = rig or calibration_rig()
    values = {"seed": lockstep_seed, "subject": {"profile": profile.name, "session_seed": session_seed},
              "emulator": {"start_pose": "neutral"},  # as after a pause in a session
              "calibration": dict(block)}
    if decoder_path is not None:
        values.update(services=[*rig.services, "decoder"],
                      decoder={"decoder_path": str(decoder_path), "expected_channels": profile.n_channels})
    rig = rig.updated(values, "calibration")
    p = rig.params_of("calibration")
    longest_s = 1.0 + 2 * p.n_targets * (p.trial_timeout_s + p.close_s + p.dwell_s)
    with compose(rig, record=record) as sim:
        calibration = sim.service("calibration")
        start = sim.now
        sim.run_for(longest_s, stop_when=lambda: calibration.done)
        seconds = (sim.now - start) / 1e6
    counts, ideal = calibration.recorded()
    metrics = calibration.ctx.metrics
    return counts, ideal, Block(p.mode, p.attenuation, len(counts), seconds, int(metrics["trials"]),
                                int(metrics["arrived"]), int(metrics["timed_out"]))


def summary(result: Report) -> dict:
    """A report as plain numbers per axis, for YAML."""
    return {"correlation": dict(zip(AXES, np.round(result.correlation, 3).tolist())),
            "r_squared": dict(zip(AXES, np.round(result.r_squared, 3).tolist()))}


def report_document(profile: SubjectProfile, seed: int, result: RigCalibration) -> dict:
    """What is written beside the decoder: both steps' held-out scores and what each block did."""
    return {"profile": profile.name, "seed": seed, "kind": result.step2_decoder.kind, "channels": profile.n_channels,
            "step1": summary(result.step1), "step2": summary(result.step2),
            "blocks": [asdict(block) for block in result.blocks]}


def fit_blocks(profile: SubjectProfile, blocks: list[tuple[np.ndarray, np.ndarray]], lag_s: float = 0.0) -> OleDecoder:
    """The OLE fitted to blocks of (counts, ideal velocities), each smoothed on its own, the rates
    of each bin against the ideal velocity ``lag_s`` earlier."""
    bin_s, window_s = profile.bin_s, profile.smoothing_window_s
    lag = round(lag_s / bin_s)
    rates_hz = np.concatenate([smoothed_hz(counts, bin_s, window_s)[lag:] for counts, _ in blocks])
    ideal = np.concatenate([ideal[:len(ideal) - lag] for _, ideal in blocks])
    return fit_step(rates_hz, ideal, bin_s=bin_s, window_s=window_s)
