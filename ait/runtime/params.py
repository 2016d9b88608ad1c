"""Typed service parameters: a frozen dataclass per service, overridable from YAML and the CLI.

Each field has a default, a unit in its name and a one-line doc (``param(0.15, "...")``). A rig
config file is a YAML mapping with one section per service name; a service reads its own section
and ignores the others, and refuses keys it does not know, so a typo never goes unnoticed. Command-
line overrides are ``key=value`` pairs whose values are read as YAML (``gain=2``, ``box=[0, 1]``).
"""

import dataclasses
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path

import yaml


class ParamError(ValueError):
    """A config that cannot be applied; the message names the file or flag, the key and why."""


def param(default, doc: str):
    """A parameter field: its default and a one-line description (shown by ``ait services``)."""
    if isinstance(default, (list, dict, set)):
        raise TypeError("use a tuple for sequence defaults: parameters are immutable")
    return dataclasses.field(default=default, metadata={"doc": doc})


def load_config(path: str | Path | None) -> Mapping:
    """Reads a rig config file: a mapping from service name to that service's parameters."""
    if path is None:
        return {}
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ParamError(f"{path}: cannot read config: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, Mapping) or not all(isinstance(v, Mapping | None) for v in data.values()):
        raise ParamError(f"{path}: a config is a mapping of service name to a mapping of parameters")
    return data


def build_params(params_cls: type, section: Mapping | None = None, overrides: Sequence[str] = (),
                 source: str = "config"):
    """The service's parameters: defaults, then its config section, then ``key=value`` overrides."""
    values = dict(_checked(params_cls, section or {}, source))
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep:
            raise ParamError(f"--set {item!r}: expected key=value")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ParamError(f"--set {item!r}: {exc}") from None
        values.update(_checked(params_cls, {key.strip(): value}, "--set"))
    return params_cls(**values)


def describe(params_cls: type) -> list[tuple[str, str, object, str]]:
    """(name, type, default, doc) of every parameter, for help texts."""
    hints = typing.get_type_hints(params_cls)
    return [(f.name, _type_name(hints[f.name]), f.default, f.metadata.get("doc", ""))
            for f in dataclasses.fields(params_cls)]


def _checked(params_cls: type, section: Mapping, source: str):
    hints = typing.get_type_hints(params_cls)
    names = {f.name for f in dataclasses.fields(params_cls)}
    for key, value in section.items():
        if key not in names:
            known = ", ".join(sorted(names)) or "none"
            raise ParamError(f"{source}: unknown parameter {key!r} for {params_cls.__name__} (known: {known})")
        try:
            yield key, _coerce(value, hints[key])
        except (TypeError, ValueError) as exc:
            raise ParamError(f"{source}: parameter {key!r}: {exc}") from None


def _coerce(value, hint):
    """``value`` as type ``hint``; only lossless conversions (an int for a float, a list for a tuple)."""
    origin = typing.get_origin(hint)
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, Sequence) or isinstance(value, str):
            raise TypeError(f"expected a sequence, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0]) for v in value)
        if len(args) != len(value):
            raise ValueError(f"expected {len(args)} values, got {len(value)}")
        return tuple(_coerce(v, a) for v, a in zip(value, args))
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TypeError(f"expected a number, got {value!r}")
        return float(value)
    if hint is int or hint is bool or hint is str:
        if type(value) is not hint:
            raise TypeError(f"expected {hint.__name__}, got {value!r}")
        return value
    raise TypeError(f"unsupported parameter type {hint}")


def _type_name(hint) -> str:
    return getattr(hint, "__name__", str(hint)) if typing.get_origin(hint) is None else str(hint)
