"""One lockstep rig from a rig config: every study, calibration, replay and benchmark builds its
rig here, so that a config means the same rig wherever it is run."""

from collections.abc import Mapping
from pathlib import Path

from ait.rig.config import RigConfig
from ait.runtime.lockstep import DEFAULT_START_UTIME, Lockstep


def compose(config: RigConfig, *, start_utime: int = DEFAULT_START_UTIME, record: Path | None = None,
            start_ids: Mapping[str, int] | None = None) -> Lockstep:
    """The config's services on one virtual clock, each with its parameters, on the config's seed;
    not yet started (tap it or publish to it first). The config's injected loss applies to every service;
    ``start_ids``: a service's start id where not the seed's (a replay gives the log's)."""
    sim = Lockstep(seed=config.seed, start_utime=start_utime, record=record, loss=config.inject_loss,
                   start_ids=start_ids)
    for service_cls in config.classes:
        sim.add(service_cls, config.params_of(service_cls.name))
    return sim
