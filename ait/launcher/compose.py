"""Reading ``compose.yaml`` as the launcher needs it: what to run, with what environment, how to
restart it and in which order.

Only the fields a local process has a use for are read; images, volumes and healthchecks are
Docker's business. ``${VAR}``, ``${VAR:-default}``, ``${VAR-default}``, ``$VAR`` and ``$$`` are
expanded in every value, as compose does, so one file serves ``docker compose`` and ``ait rig up``.
"""

import os
import re
import shlex
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import yaml

from ait.config_error import ConfigError

RESTART_POLICIES = ("no", "always", "on-failure", "unless-stopped")
_VARIABLE = re.compile(
    r"\$(?:(?P<escaped>\$)"
    r"|\{(?P<braced>\w+)(?:(?P<operator>:?-)(?P<default>[^}]*))?\}"
    r"|(?P<bare>\w+)"
    r"|(?P<unsupported>\{[^}]*\}?))"
)


class ComposeError(ConfigError):
    """A compose file the launcher cannot use; the message names the file and the field."""


@dataclass(frozen=True)
class Restart:
    """A ``restart:`` policy. Under a launcher that stops everything together, ``unless-stopped``
    and ``always`` are the same."""

    policy: str = "no"
    max_retries: int | None = None  # on-failure only; None: no limit

    def wants_restart(self, exit_code: int, restarts_so_far: int) -> bool:
        if self.policy in ("always", "unless-stopped"):
            return True
        if self.policy == "on-failure":
            return exit_code != 0 and (self.max_retries is None or restarts_so_far < self.max_retries)
        return False


@dataclass(frozen=True)
class ServiceSpec:
    name: str
    command: tuple[str, ...]
    environment: dict[str, str]
    restart: Restart
    depends_on: tuple[str, ...]
    profiles: tuple[str, ...] = ()  # started only with one of these profiles active (none: always)

    @property
    def runs(self) -> str | None:
        """The service an ``ait run NAME`` command runs, else None."""
        return self.command[2] if self.command[:2] == ("ait", "run") and len(self.command) > 2 else None


@dataclass(frozen=True)
class Compose:
    path: Path
    services: dict[str, ServiceSpec]  # in start order: every service after those it depends on

    @property
    def project_dir(self) -> Path:
        """The folder relative paths are taken from, as compose takes them."""
        return self.path.parent

    def select(self, only=(), excluded=(), profiles=(), rig_services=None) -> list[ServiceSpec]:
        """The services to start, in start order: ``only`` these (all when empty), minus ``excluded``.
        As with compose, a service with profiles starts when one of them is active or it is named in
        ``only``; given the ``rig_services`` of a rig config, a service that runs a rig service starts
        when the config names it or one of its profiles is active."""
        unknown = sorted((set(only) | set(excluded)) - set(self.services))
        if unknown:
            raise ComposeError(f"{self.path}: no service named {', '.join(unknown)}; "
                               f"services: {', '.join(self.services)}")

        def by_default(spec: ServiceSpec) -> bool:
            active = bool(set(spec.profiles) & set(profiles))
            if rig_services is not None and spec.runs is not None:
                return spec.runs in rig_services or active
            return not spec.profiles or active

        selected = [spec for name, spec in self.services.items()
                    if (name in only or not only and by_default(spec)) and name not in excluded]
        if not selected:
            raise ComposeError(f"{self.path}: no service left to start")
        return selected


def load_compose(path: Path, env: Mapping[str, str] = os.environ) -> Compose:
    """Reads a compose file, expanding variables from ``env``."""
    path = Path(path)
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ComposeError(f"{path}: cannot read: {exc}") from exc
    services = document.get("services") if isinstance(document, dict) else None
    if not isinstance(services, dict) or not services:
        raise ComposeError(f"{path}: services: expected a mapping of service names to services")
    services = _interpolate(services, env, f"{path}: services")
    specs = {name: _service(name, fields, path) for name, fields in services.items()}
    return Compose(path, {name: specs[name] for name in _start_order(specs, path)})


def _service(name: str, fields, path: Path) -> ServiceSpec:
    where = f"{path}: services.{name}"
    if not isinstance(fields, dict):
        raise ComposeError(f"{where}: expected a mapping of fields")
    return ServiceSpec(
        name=name,
        command=_command(fields.get("command"), f"{where}.command"),
        environment=_environment(fields.get("environment", {}), f"{where}.environment"),
        restart=_restart(fields.get("restart", "no"), f"{where}.restart"),
        depends_on=_depends_on(fields.get("depends_on", ()), f"{where}.depends_on"),
        profiles=_profiles(fields.get("profiles", ()), f"{where}.profiles"),
    )


def _profiles(profiles, where: str) -> tuple[str, ...]:
    if not isinstance(profiles, (list, tuple)) or not all(isinstance(p, str) and p for p in profiles):
        raise ComposeError(f"{where}: expected a list of profile names")
    return tuple(profiles)


def _command(command, where: str) -> tuple[str, ...]:
    if isinstance(command, str):
        command = shlex.split(command)
    if not isinstance(command, list) or not command or not all(isinstance(w, str) for w in command):
        raise ComposeError(f"{where}: expected a command (a string or a list of strings); the launcher "
                           f"has no image to take a default command from")
    return tuple(command)


def _environment(environment, where: str) -> dict[str, str]:
    """Both compose forms; a variable without a value is taken from the launcher's environment,
    which every service inherits anyway."""
    if isinstance(environment, dict):
        pairs = environment.items()
    elif isinstance(environment, list) and all(isinstance(item, str) for item in environment):
        pairs = [item.split("=", 1) if "=" in item else (item, None) for item in environment]
    else:
        raise ComposeError(f"{where}: expected a mapping or a list of KEY=VALUE strings")
    return {key: _env_value(value) for key, value in pairs if value is not None}


def _env_value(value) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def _restart(value, where: str) -> Restart:
    if value is False:  # PyYAML (YAML 1.1) reads a bare `no` as false; compose (YAML 1.2) as "no"
        value = "no"
    policy, _, max_retries = str(value).partition(":")
    if policy not in RESTART_POLICIES or (max_retries and policy != "on-failure"):
        raise ComposeError(f"{where}: {value!r} is not a restart policy; use one of "
                           f"{', '.join(RESTART_POLICIES)} or on-failure:MAX")
    if not max_retries:
        return Restart(policy)
    if not max_retries.isdigit():
        raise ComposeError(f"{where}: {value!r}: the retry limit after on-failure: must be a whole number")
    return Restart(policy, int(max_retries))


def _depends_on(depends_on, where: str) -> tuple[str, ...]:
    """Both compose forms; conditions (``service_healthy``, ...) order the start but are not
    waited for."""
    if isinstance(depends_on, (list, tuple, dict)) and all(isinstance(name, str) for name in depends_on):
        return tuple(depends_on)
    raise ComposeError(f"{where}: expected a list of service names or a mapping of them to conditions")


def _start_order(specs: dict[str, ServiceSpec], path: Path) -> list[str]:
    """Dependencies first, otherwise in file order."""
    order: list[str] = []
    visiting: list[str] = []

    def visit(name: str) -> None:
        if name in order:
            return
        if name in visiting:
            cycle = " -> ".join([*visiting[visiting.index(name):], name])
            raise ComposeError(f"{path}: services.{name}.depends_on: dependency cycle {cycle}")
        visiting.append(name)
        for dependency in specs[name].depends_on:
            if dependency not in specs:
                raise ComposeError(f"{path}: services.{name}.depends_on: no service named {dependency!r}")
            visit(dependency)
        visiting.pop()
        order.append(name)

    for name in specs:
        visit(name)
    return order


def _interpolate(value, env: Mapping[str, str], where: str):
    if isinstance(value, dict):
        return {key: _interpolate(item, env, f"{where}.{key}") for key, item in value.items()}
    if isinstance(value, list):
        return [_interpolate(item, env, f"{where}[{i}]") for i, item in enumerate(value)]
    if isinstance(value, str):
        return _VARIABLE.sub(lambda match: _substitute(match, env, where), value)
    return value


def _substitute(match: re.Match, env: Mapping[str, str], where: str) -> str:
    if match["escaped"]:
        return "$"
    if match["unsupported"] is not None:
        raise ComposeError(f"{where}: cannot expand ${match['unsupported']}; the launcher knows "
                           f"${{VAR}}, ${{VAR:-default}}, ${{VAR-default}}, $VAR and $$")
    name = match["braced"] or match["bare"]
    value = env.get(name)
    if (match["operator"] == ":-" and not value) or (match["operator"] == "-" and value is None):
        return match["default"]
    return value or ""
