"""The rig config: which services run, each one's parameters, where OBJECTS come from, the seed.

One typed description serves both ways to run the rig: :func:`ait.rig.lockstep.compose` builds a
lockstep rig from it, and ``ait rig up --config`` hands the same file to every real-time service,
each of which reads its own section (``ait run NAME --config``). It pickles, for a study to ship to
workers, and round-trips through YAML::

    seed: 3                      # each service's random stream derives from it
    objects_from: ground_truth   # vision (camera + perception), ground_truth (sim_objects) or none
    services: [emulator, servo, assist, subject, decoder, trials, monitor]
    assist:                      # a section per service: its parameters, sections nested
      alpha_min: 0.3
      hand: {release_threshold: 0.5}
    inject_loss: {USER_COMMAND: 0.2}  # a fault to test under: each receiver loses this share (off: {})

Keys a file leaves out keep the defaults of the command that reads it. Overrides name the service
first: ``assist.alpha_min=0.3``, ``assist.hand.release_threshold=0.5`` (and ``seed=``,
``objects_from=``, ``services=[...]``, ``inject_loss.WAM_STATE=0.2``).
"""

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from ait.runtime.loss import LOSS_KEY, check_loss
from ait.runtime.params import ParamError, as_mapping, nested_overrides, read_yaml, with_values
from services import NAMES, UnknownService, load

# the services that give OBJECTS, by where the objects come from
OBJECT_SOURCES = {"vision": ("camera", "perception"), "ground_truth": ("sim_objects",), "none": ()}
RIG_KEYS = ("seed", "objects_from", "services", LOSS_KEY)
DEFAULT_SERVICES = ("emulator", "servo", "assist", "subject", "decoder", "trials", "monitor")
CONFIG_ENV = "AIT_RIG_CONFIG"  # the rig config a real-time service reads when given no --config


@dataclass(frozen=True)
class RigConfig:
    """Which services run with which parameters, on which seed."""

    # registered names or module:Class paths; the OBJECTS source comes from objects_from
    services: tuple[str, ...] = DEFAULT_SERVICES
    objects_from: str = "vision"  # one of OBJECT_SOURCES
    seed: int = 0
    # channel: the fraction of its messages each receiving service loses (ait.runtime.loss); none by default
    inject_loss: dict[str, float] = field(default_factory=dict)
    # by service name (the one its heartbeat gives): the parameters of every service that runs, and of
    # those that do not where they are not the defaults (a file's section for another command's rig)
    params: dict[str, object] = field(default_factory=dict)

    def __post_init__(self):
        if self.objects_from not in OBJECT_SOURCES:
            raise ParamError(f"{self.objects_from!r} is not one of {', '.join(OBJECT_SOURCES)}", "objects_from")
        others = {name for source, names in OBJECT_SOURCES.items() if source != self.objects_from for name in names}
        if clash := [name for name in self.services if name in others]:
            raise ParamError(f"{', '.join(clash)} gives OBJECTS: choose it with objects_from, not here "
                             f"(objects_from is {self.objects_from})", "services")
        defaults = {cls.name: cls.Params() for cls in self.classes}
        for name, values in self.params.items():
            if not isinstance(values, expected := self._class_of(name).Params):
                raise ParamError(f"expected {expected.__name__}, got {type(values).__name__}", name)
        params = {**defaults, **{name: values for name, values in self.params.items()
                                 if name in defaults or values != type(values)()}}
        object.__setattr__(self, "params", params)

    @property
    def names(self) -> tuple[str, ...]:
        """Every service that runs, in start order (:func:`running`)."""
        return running(self.services, self.objects_from)

    @property
    def classes(self) -> tuple[type, ...]:
        """The service class of each of :attr:`names`."""
        return tuple(_service(name, "services") for name in self.names)

    def params_of(self, name: str):
        """The parameters of the service called ``name``."""
        return self.params[name] if name in self.params else self._class_of(name).Params()

    def updated(self, values: Mapping, source: str, fixed: Sequence[str] = ()) -> "RigConfig":
        """This config with a file's or the overrides' ``values`` applied over it, checked; the rig
        keys in ``fixed`` are the command's to decide, and the values' are ignored."""
        if not isinstance(values, Mapping):
            raise ParamError("a rig config is a YAML mapping", source=source)
        changes = {key: _rig_value(key, values[key], source) for key in RIG_KEYS if key in values and key not in fixed}
        if LOSS_KEY in changes:  # the channels named join those already lossy; 0 ends a channel's loss
            changes[LOSS_KEY] = check_loss({**self.inject_loss, **values[LOSS_KEY]}, source)
        try:
            config = dataclasses.replace(self, **changes)
            params = dict(config.params)
            for name, section in values.items():
                if name not in RIG_KEYS:
                    params[name] = _section(config.params_of(name), section, name, source)
            return dataclasses.replace(config, params=params)
        except ParamError as exc:
            raise exc.within(source) from None

    def with_overrides(self, overrides: Sequence[str], fixed: Sequence[str] = ()) -> "RigConfig":
        """``service.key=value`` pairs applied (``--set``)."""
        return self.updated(nested_overrides(overrides), "--set", fixed)

    @classmethod
    def load(cls, path: str | Path | None, overrides: Sequence[str] = (), base: "RigConfig | None" = None,
             fixed: Sequence[str] = ()) -> "RigConfig":
        """``base`` (the defaults), then the file at ``path`` (if any), then the overrides."""
        config = base or cls()
        if path is not None:
            config = config.updated(read_yaml(path), str(path), fixed)
        return config.with_overrides(overrides, fixed)

    def _class_of(self, name: str) -> type:
        """A registered service, or one of those that run, by its name."""
        unregistered = {cls.name: cls for cls in self.classes if cls.name not in NAMES}
        return unregistered[name] if name in unregistered else _service(name, name)

    def as_mapping(self) -> dict:
        """Every value, as plain YAML data: the rig's keys, then a section per service."""
        return {"seed": self.seed, "objects_from": self.objects_from, "services": list(self.services),
                LOSS_KEY: dict(self.inject_loss), **{name: as_mapping(values) for name, values in self.params.items()}}

    def to_yaml(self) -> str:
        return yaml.dump(self.as_mapping(), Dumper=_Dumper, sort_keys=False)


class _Dumper(yaml.SafeDumper):
    """Lists (corners, gains, service names) on one line, sections as blocks."""


_Dumper.add_representer(list, lambda dumper, data: dumper.represent_sequence("tag:yaml.org,2002:seq", data,
                                                                             flow_style=True))


def running(services: Sequence[str], objects_from: str) -> tuple[str, ...]:
    """Every service that runs: the registered ones in the rig's start order, then the others."""
    wanted = dict.fromkeys((*services, *OBJECT_SOURCES[objects_from]))
    return (*(name for name in NAMES if name in wanted), *(name for name in wanted if name not in NAMES))


def rig_seed(data: Mapping, source: str) -> int | None:
    """The seed a config file gives, if it gives one."""
    return _rig_value("seed", data["seed"], source) if "seed" in data else None


def rig_loss(data: Mapping, source: str) -> dict[str, float]:
    """The loss a config file injects: none unless it says."""
    return check_loss(data.get(LOSS_KEY) or {}, source)


def _service(name: str, key: str, source: str = "") -> type:
    try:
        return load(name)
    except (UnknownService, ImportError, AttributeError) as exc:
        raise ParamError(f"no such service: {exc}", key, source) from None


def _section(params, values, name: str, source: str):
    try:
        return with_values(params, values, source)
    except ParamError as exc:
        raise exc.within(source, name) from None


def _rig_value(key: str, value, source: str):
    if key == "seed" and (type(value) is not int or value < 0):
        raise ParamError(f"expected a whole number >= 0, got {value!r}", key, source)
    if key == "objects_from" and not isinstance(value, str):
        raise ParamError(f"expected one of {', '.join(OBJECT_SOURCES)}, got {value!r}", key, source)
    if key == "services":
        if isinstance(value, str) or not isinstance(value, Sequence) or not all(isinstance(v, str) for v in value):
            raise ParamError(f"expected a list of service names, got {value!r}", key, source)
        return tuple(value)
    if key == LOSS_KEY:
        return check_loss(value, source)
    return value
