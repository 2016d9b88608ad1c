"""Reading compose files: the forms compose allows, and clear refusals of the ones it does not."""

import re
import textwrap

import pytest

from ait.launcher.compose import ComposeError, Restart, load_compose


def one_service(compose_file, fields: str, env=None):
    """Service ``a`` of a file that has only it, with these fields."""
    indented = textwrap.indent(textwrap.dedent(fields).strip(), "    ")
    compose = load_compose(compose_file(f"services:\n  a:\n{indented}\n"), env or {})
    return compose.services["a"]


def test_a_string_command_is_split_as_a_shell_would_split_it(compose_file):
    assert one_service(compose_file, """command: python -c 'print("a b")'""").command == \
        ("python", "-c", 'print("a b")')
    assert one_service(compose_file, "command: [ait, run, monitor]").command == ("ait", "run", "monitor")


def test_environment_from_an_extension_anchor_is_merged_and_overridden(compose_file):
    path = compose_file("""
        x-environment: &environment
          LCM_DEFAULT_URL: udpm://239.255.76.67:7667?ttl=0
          MODE: shared
        services:
          a:
            command: [ait]
            environment:
              <<: *environment
              MODE: own
              RETRIES: 3
              VERBOSE: true
              FROM_LAUNCHER:
          b:
            command: [ait]
            environment: *environment
        """)
    services = load_compose(path, {}).services
    assert services["a"].environment == {"LCM_DEFAULT_URL": "udpm://239.255.76.67:7667?ttl=0",
                                         "MODE": "own", "RETRIES": "3", "VERBOSE": "true"}
    assert services["b"].environment == {"LCM_DEFAULT_URL": "udpm://239.255.76.67:7667?ttl=0",
                                         "MODE": "shared"}


def test_environment_as_a_list(compose_file):
    service = one_service(compose_file, """
        command: [ait]
        environment: ["A=1", "B=x=y", "EMPTY=", "FROM_LAUNCHER"]
        """)
    assert service.environment == {"A": "1", "B": "x=y", "EMPTY": ""}


@pytest.mark.parametrize("value, env, expected", [
    ("${URL:-udpm://default}", {}, "udpm://default"),
    ("${URL:-udpm://default}", {"URL": ""}, "udpm://default"),
    ("${URL:-udpm://default}", {"URL": "memq://"}, "memq://"),
    ("${URL-udpm://default}", {"URL": ""}, ""),
    ("${URL-udpm://default}", {}, "udpm://default"),
    ("${URL}/x", {"URL": "memq://"}, "memq:///x"),
    ("$URL", {"URL": "memq://"}, "memq://"),
    ("$UNSET", {}, ""),
    ("cost $$5", {}, "cost $5"),
])
def test_variables_are_expanded_as_compose_expands_them(compose_file, value, env, expected):
    service = one_service(compose_file, f"command: [ait]\nenvironment:\n  V: '{value}'", env)
    assert service.environment["V"] == expected


def test_an_expansion_the_launcher_does_not_know_is_refused(compose_file):
    with pytest.raises(ComposeError, match=r"compose.yaml: services.a.command\[1\]: cannot expand \$\{URL:\?"):
        one_service(compose_file, "command: [ait, '${URL:?needed}']")


@pytest.mark.parametrize("value, expected", [
    ("'no'", Restart("no")),
    ("no", Restart("no")),  # YAML 1.1 reads it as false
    ("always", Restart("always")),
    ("unless-stopped", Restart("unless-stopped")),
    ("on-failure", Restart("on-failure")),
    ("on-failure:3", Restart("on-failure", 3)),
])
def test_restart_forms(compose_file, value, expected):
    assert one_service(compose_file, f"command: [ait]\nrestart: {value}").restart == expected
    assert one_service(compose_file, "command: [ait]").restart == Restart("no")


@pytest.mark.parametrize("restart, exit_code, restarts_so_far, wanted", [
    (Restart("no"), 1, 0, False),
    (Restart("always"), 0, 100, True),
    (Restart("unless-stopped"), -9, 0, True),
    (Restart("on-failure"), 0, 0, False),
    (Restart("on-failure"), -9, 100, True),
    (Restart("on-failure", 2), 1, 1, True),
    (Restart("on-failure", 2), 1, 2, False),
])
def test_which_exits_each_policy_restarts(restart, exit_code, restarts_so_far, wanted):
    assert restart.wants_restart(exit_code, restarts_so_far) is wanted


@pytest.mark.parametrize("value", ["sometimes", "always:3", "on-failure:many"])
def test_a_bad_restart_policy_is_refused_with_its_field(compose_file, value):
    with pytest.raises(ComposeError, match=rf"compose.yaml: services.a.restart: '{value}'"):
        one_service(compose_file, f"command: [ait]\nrestart: {value}")


def test_services_start_after_those_they_depend_on_otherwise_in_file_order(compose_file):
    path = compose_file("""
        services:
          monitor: {command: [ait], depends_on: {logger: {condition: service_started}}}
          teleop: {command: [ait]}
          logger: {command: [ait], depends_on: [bus]}
          bus: {command: [ait]}
        """)
    assert list(load_compose(path, {}).services) == ["bus", "logger", "monitor", "teleop"]


def test_a_dependency_cycle_is_refused(compose_file):
    path = compose_file("""
        services:
          a: {command: [ait], depends_on: [b]}
          b: {command: [ait], depends_on: [a]}
        """)
    with pytest.raises(ComposeError, match="dependency cycle a -> b -> a"):
        load_compose(path, {})


@pytest.mark.parametrize("text, message", [
    ("services: [a, b]", "compose.yaml: services: expected a mapping"),
    ("services:\n  a: {command: [ait]\n", "compose.yaml: cannot read"),
    ("services:\n  a: {image: ait-rig}", "compose.yaml: services.a.command: expected a command"),
    ("services:\n  a: {command: [ait, 3]}", "compose.yaml: services.a.command: expected a command"),
    ("services:\n  a: {command: [ait], environment: A=1}", "compose.yaml: services.a.environment: expected"),
    ("services:\n  a: {command: [ait], depends_on: b}", "compose.yaml: services.a.depends_on: expected"),
    ("services:\n  a: {command: [ait], depends_on: [b]}", "compose.yaml: services.a.depends_on: no service named 'b'"),
])
def test_a_bad_file_is_refused_naming_the_file_and_the_field(compose_file, text, message):
    with pytest.raises(ComposeError, match=re.escape(message)):
        load_compose(compose_file(text), {})


def test_a_missing_file_is_refused(tmp_path):
    with pytest.raises(ComposeError, match="missing.yaml: cannot read"):
        load_compose(tmp_path / "missing.yaml")


def test_selecting_services(compose_file):
    compose = load_compose(compose_file("services: {a: {command: [ait]}, b: {command: [ait]}, c: {command: [ait]}}"))
    assert [s.name for s in compose.select()] == ["a", "b", "c"]
    assert [s.name for s in compose.select(only=("c", "a"))] == ["a", "c"]
    assert [s.name for s in compose.select(excluded=("b",))] == ["a", "c"]
    with pytest.raises(ComposeError, match="no service named d; services: a, b, c"):
        compose.select(only=("d",))
    with pytest.raises(ComposeError, match="no service left to start"):
        compose.select(only=("a",), excluded=("a",))


def test_a_service_with_profiles_starts_with_one_of_them_or_when_named(compose_file):
    compose = load_compose(compose_file(
        "services: {a: {command: [ait]}, t: {command: [ait], profiles: [teleop]}, "
        "s: {command: [ait], profiles: [sim]}}"))
    assert [s.name for s in compose.select()] == ["a"]
    assert [s.name for s in compose.select(profiles=("teleop",))] == ["a", "t"]
    assert [s.name for s in compose.select(profiles=("teleop", "sim"), excluded=("a",))] == ["t", "s"]
    assert [s.name for s in compose.select(only=("s",))] == ["s"], "named, it starts without its profile"


def test_profiles_must_be_a_list_of_names(compose_file):
    with pytest.raises(ComposeError, match=re.escape("services.a.profiles: expected a list of profile names")):
        one_service(compose_file, "command: [ait]\nprofiles: teleop")
