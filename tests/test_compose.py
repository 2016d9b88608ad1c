"""compose.yaml: valid by the Compose Specification, and consistent with the rig it starts."""

import argparse
import json
import re
import shutil
import subprocess
from pathlib import Path

import jsonschema
import pytest
import yaml

from ait.cli import build_parser
from ait.contract import CHANNELS
from ait.launcher.compose import load_compose
from services import NAMES, load

REPO = Path(__file__).resolve().parents[1]
COMPOSE_FILE = REPO / "compose.yaml"
SCHEMA_FILE = REPO.parent / "shared" / "schemas" / "compose-spec.json"
RESTART = re.compile(r"no|always|unless-stopped|on-failure(:\d+)?")


@pytest.fixture(scope="module")
def document() -> dict:
    return yaml.safe_load(COMPOSE_FILE.read_text())


def ait_commands() -> dict[str, argparse.Namespace]:
    """Each ``ait`` command of a service, parsed as ``ait`` would parse it (argparse exits on a bad one)."""
    parser = build_parser()
    return {name: parser.parse_args(spec.command[1:])
            for name, spec in load_compose(COMPOSE_FILE).services.items() if spec.command[0] == "ait"}


def test_the_file_follows_the_compose_specification(document):
    if not SCHEMA_FILE.is_file():
        pytest.skip(f"the Compose Specification schema is not at {SCHEMA_FILE} (the shared folder "
                    f"beside the repo)")
    schema = json.loads(SCHEMA_FILE.read_text())
    errors = jsonschema.validators.validator_for(schema)(schema).iter_errors(document)
    assert not [f"{'.'.join(map(str, e.absolute_path))}: {e.message}" for e in errors]


def test_every_service_uses_the_host_network(document):
    assert {name: s.get("network_mode") for name, s in document["services"].items()} == \
        {name: "host" for name in document["services"]}, "ttl=0 multicast does not cross a bridge network"


def test_every_command_is_an_ait_subcommand(document):
    assert set(ait_commands()) == set(document["services"]), "the image has the rig's tools as `ait` subcommands"


# the calibration experimenter keeps what it records in memory, for the calibration run that hosts it
LOCKSTEP_ONLY = ("calibration",)


def test_every_registered_service_runs_with_contract_channels():
    run = {name: args.service for name, args in ait_commands().items() if args.command == "run"}
    assert sorted(run.values()) == sorted(set(NAMES) - set(LOCKSTEP_ONLY)), "one compose service per registered service"
    for compose_name, service in run.items():
        service_cls = load(service)
        assert service_cls.name == compose_name, "the compose name is the name its heartbeat gives"
        channels = {i.channel for i in service_cls.inputs} | set(service_cls.outputs)
        assert channels <= set(CHANNELS), f"{service}: channels not in ait/contract.py"


def test_restart_policies_are_valid(document):
    for name, service in document["services"].items():
        assert RESTART.fullmatch(service.get("restart", "no")), f"{name}: restart: {service['restart']!r}"


def test_a_container_that_fails_its_configuration_is_not_restarted_for_ever():
    for name, spec in load_compose(COMPOSE_FILE, {}).services.items():
        assert spec.restart.policy == "on-failure" and spec.restart.max_retries is not None, \
            f"{name}: restart: a bounded on-failure policy (Docker cannot tell EXIT_CONFIG from a crash)"


def test_the_lcm_url_is_defined_once_and_given_to_every_service():
    definitions = re.findall(r"^\s*-?\s*LCM_DEFAULT_URL\s*[:=]", COMPOSE_FILE.read_text(), re.MULTILINE)
    assert len(definitions) == 1
    urls = {spec.environment.get("LCM_DEFAULT_URL") for spec in load_compose(COMPOSE_FILE, {}).services.values()}
    assert urls == {""}, "without LCM_DEFAULT_URL set, none: each service takes its rig's bus"
    for env, rig in (({}, "0"), ({"AIT_RIG_ID": "2"}, "2")):
        rigs = {spec.environment.get("AIT_RIG_ID") for spec in load_compose(COMPOSE_FILE, env).services.values()}
        assert rigs == {rig}, "every service of a rig has its id"


def test_every_running_service_is_checked_by_its_own_heartbeat(document):
    services = document["services"]
    running = {name for name, args in ait_commands().items() if args.command == "run"}
    assert running <= {name for name, service in services.items() if "healthcheck" in service}
    parser = build_parser()
    for name, service in services.items():
        if "healthcheck" not in service:
            continue
        test = service["healthcheck"]["test"]
        assert test[:2] == ["CMD", "ait"], f"{name}: healthcheck {test}"
        check = parser.parse_args(test[2:])
        assert (check.command, check.name) == ("health", name)


def test_the_file_keeps_to_what_compose_1_29_reads(document):
    # Debian bookworm's docker-compose 1.29 refuses a top-level `name:` ("does not match any of the
    # regexes: '^x-'"); scripts/containers names the project instead (-p ait-rig)
    assert set(document) <= {"services", "volumes", "networks", "secrets", "configs"} | \
        {key for key in document if key.startswith("x-")}


def test_the_real_time_override_names_only_the_500_hz_loops(document):
    override = yaml.safe_load((REPO / "compose.rt.yaml").read_text())
    assert set(override) == {"services"}
    assert set(override["services"]) == {"emulator", "servo"}
    assert all("cap_add" in document["services"][name] for name in override["services"])


@pytest.mark.skipif(not shutil.which("docker-compose"), reason="no docker-compose (Debian's 1.29) here")
@pytest.mark.parametrize("files", [["compose.yaml"], ["compose.yaml", "compose.rt.yaml"]])
def test_docker_compose_1_29_accepts_the_files(files):
    run = subprocess.run(["docker-compose", "-p", "ait-rig", *(a for f in files for a in ("-f", str(REPO / f))),
                          "--profile", "teleop", "--profile", "sim", "config", "-q"],
                         capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 0, run.stderr
