"""Typed service parameters: a frozen dataclass per service, with nested sections, set from YAML
and the command line.

Each field has a default, a unit in its name and a one-line doc (``param(0.15, "...")``). A field
whose default is itself a frozen dataclass of parameters is a section: a nested mapping in YAML
(``hand: {release_threshold: 0.5}``), a dotted key on the command line (``hand.release_threshold``).
A Params class checks its own values in ``__post_init__`` and refuses a bad one with
``ParamError(reason, key=...)``; types are checked here, before it is built.

Overrides are ``PATH=VALUE`` pairs whose values are read as YAML (``gain=2``, ``box=[0, 1]``). On
one service (``ait run NAME``) a path is ``key`` or ``section.key``; on a rig or a study it starts
with the service's name (``assist.alpha_min``, ``assist.hand.release_threshold``). Every error names
where the value came from (the file or ``--set``), its full key and the reason.
"""

import dataclasses
import typing
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import yaml

from ait.config_error import ConfigError


class ParamError(ConfigError):
    """A parameter that cannot be applied: where it came from, its key and why."""

    def __init__(self, reason: str, key: str = "", source: str = ""):
        super().__init__(reason, key, source)
        self.reason, self.key, self.source = reason, key, source

    def __str__(self) -> str:
        return ": ".join(part for part in (self.source, self.key, self.reason) if part)

    def within(self, source: str = "", prefix: str = "") -> "ParamError":
        """This error as seen from a file or flag, under a section or a service."""
        key = ".".join(part for part in (prefix, self.key) if part)
        return ParamError(self.reason, key, self.source or source)


def param(default, doc: str):
    """A parameter field: its default and a one-line description (shown by ``ait services``). A
    frozen dataclass of parameters as the default makes the field a section."""
    if isinstance(default, (list, dict, set)):
        raise TypeError("use a tuple for sequence defaults: parameters are immutable")
    return dataclasses.field(default=default, metadata={"doc": doc})


def is_section(value) -> bool:
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


def read_yaml(path: str | Path) -> Mapping:
    """A YAML mapping from ``path`` (empty for an empty file)."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ParamError(f"cannot read: {exc}", source=str(path)) from None
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise ParamError("a config is a YAML mapping", source=str(path))
    return data


def nested_overrides(overrides: Sequence[str]) -> dict:
    """``PATH=VALUE`` pairs as one nested mapping (``a.b=1`` -> ``{"a": {"b": 1}}``)."""
    tree: dict = {}
    for item in overrides:
        path, sep, text = item.partition("=")
        keys = [key.strip() for key in path.split(".")]
        if not sep or not all(keys):
            raise ParamError(f"expected key=value or section.key=value, got {item!r}", source="--set")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ParamError(f"cannot read {text!r}: {exc}", path.strip(), "--set") from None
        node = tree
        for depth, key in enumerate(keys[:-1]):
            node = node.setdefault(key, {})
            if not isinstance(node, dict):
                raise ParamError("is set both as a value and as a section", ".".join(keys[:depth + 1]), "--set")
        node[keys[-1]] = value
    return tree


def with_values(params, values: Mapping | None, source: str):
    """``params`` (a Params instance) with ``values`` (a nested mapping) applied over it, checked."""
    if not values:
        return params
    if not isinstance(values, Mapping):
        raise ParamError(f"expected a mapping of parameters, got {values!r}", source=source)
    fields = {f.name: f for f in dataclasses.fields(params)}
    hints = typing.get_type_hints(type(params))
    changes = {}
    for key, value in values.items():
        if key not in fields:
            known = ", ".join(fields) or "none"
            raise ParamError(f"unknown parameter of {type(params).__name__} (known: {known})", str(key), source)
        current = getattr(params, key)
        try:
            changes[key] = (with_values(current, value, source) if is_section(current)
                            else _coerce(value, hints[key]))
        except ParamError as exc:
            raise exc.within(source, key) from None
        except (TypeError, ValueError) as exc:
            raise ParamError(str(exc), key, source) from None
    try:
        return dataclasses.replace(params, **changes)
    except ParamError as exc:
        raise exc.within(source) from None


def build_params(params_cls: type, section: Mapping | None = None, overrides: Sequence[str] = (),
                 source: str = "config", section_key: str = ""):
    """A service's parameters: defaults, then its config section (whose keys an error names under
    ``section_key``, the service's name in a rig config), then ``key=value`` overrides."""
    try:
        params = with_values(params_cls(), section, source)
    except ParamError as exc:
        raise exc.within(source, section_key) from None
    return with_values(params, nested_overrides(overrides), "--set")


def as_mapping(params) -> dict:
    """Every value of ``params`` as plain YAML data, sections nested, tuples as lists."""
    return {f.name: _plain(getattr(params, f.name)) for f in dataclasses.fields(params)}


def describe(params_cls: type) -> list[tuple[str, str, object, str]]:
    """(dotted name, type, default, doc) of every parameter, sections flattened, for help texts."""
    return list(_described(params_cls(), ""))


def _described(params, prefix: str) -> Iterator[tuple[str, str, object, str]]:
    hints = typing.get_type_hints(type(params))
    for f in dataclasses.fields(params):
        value, name = getattr(params, f.name), prefix + f.name
        if is_section(value):
            yield from _described(value, name + ".")
        else:
            yield name, _type_name(hints[f.name]), value, f.metadata.get("doc", "")


def _plain(value):
    if is_section(value):
        return as_mapping(value)
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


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
