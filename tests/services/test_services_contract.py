"""Every registered service keeps the runtime's rules: a valid declaration block on the contract,
and no transport or clock of its own."""

import ast
from pathlib import Path

import pytest

from ait.contract import CHANNELS
from services import NAMES, UnknownService, load

SERVICES_DIR = Path(__file__).resolve().parents[2] / "services"
FORBIDDEN_IMPORTS = {"lcm", "time", "datetime"}


@pytest.mark.parametrize("name", NAMES)
def test_declarations_name_contract_channels_and_real_methods(name):
    cls = load(name)
    cls.check_declarations()
    assert cls.name == name
    assert {i.channel for i in cls.inputs} | set(cls.outputs) <= CHANNELS.keys()
    assert cls.__doc__, "a service says in one line what it is for"


def test_every_service_folder_is_registered():
    """Each folder's service is registered, under its name or (servo_standby: the servo) as a role of it."""
    folders = {path.parent.name for path in SERVICES_DIR.glob("*/__init__.py")}
    assert folders == {load(name).__module__.split(".")[1] for name in NAMES}
    assert folders <= set(NAMES)


def test_an_unknown_service_name_lists_the_known_ones():
    with pytest.raises(UnknownService, match="unknown service 'nope'; known: .*monitor"):
        load("nope")


@pytest.mark.parametrize("path", sorted(SERVICES_DIR.rglob("*.py")), ids=lambda p: str(p.relative_to(SERVICES_DIR)))
def test_service_code_never_touches_lcm_or_the_system_clock(path):
    tree = ast.parse(path.read_text())
    imported = {alias.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import)
                for alias in node.names}
    imported |= {node.module.split(".")[0] for node in ast.walk(tree)
                 if isinstance(node, ast.ImportFrom) and node.module}
    assert not imported & FORBIDDEN_IMPORTS, "time and transport come from the runtime"
