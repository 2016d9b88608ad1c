"""The layout's rules, read from the imports as a static walker sees them: a service imports only
``ait`` and its own modules, the registry is the one module that imports them all, the platform and
the scripts that run a rig reach services through the registry and build rigs from a rig config;
and ``ait run monitor`` stays light."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from services import NAMES, load

REPO = Path(__file__).resolve().parents[1]
REGISTRY = REPO / "services" / "__init__.py"
# benchmarks that time one algorithm on its own, beside the rig rather than in one
ALGORITHM_BENCHMARKS = ("bench_camera.py", "bench_decoder.py", "bench_perception.py")
HEAVY = ("pybullet", "open3d", "numba")


def imported_modules(path: Path) -> set[str]:
    """Every module an ``import`` or ``from ... import`` anywhere in the file names (absolute)."""
    tree = ast.parse(path.read_text(), str(path))
    names = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    return names | {node.module for node in ast.walk(tree)
                    if isinstance(node, ast.ImportFrom) and node.module and node.level == 0}


def service_of(module: str) -> str | None:
    """``services.assist.envelopes`` -> ``assist``; the registry (``services``) -> None."""
    parts = module.split(".")
    return parts[1] if parts[0] == "services" and len(parts) > 1 else None


def python_files(folder: str) -> list[Path]:
    return sorted((REPO / folder).rglob("*.py"))


def relative(path: Path) -> str:
    return str(path.relative_to(REPO))


@pytest.mark.parametrize("path", [p for p in python_files("services") if p != REGISTRY], ids=relative)
def test_a_service_imports_no_other_service(path):
    own = path.relative_to(REPO / "services").parts[0]
    others = {m for m in imported_modules(path) if service_of(m) not in (None, own)}
    assert not others, f"{own} imports another service: {sorted(others)}; shared types belong in ait/"


@pytest.mark.parametrize("path", python_files("ait"), ids=relative)
def test_the_platform_reaches_services_only_through_the_registry(path):
    assert not {m for m in imported_modules(path) if service_of(m)}, "from services import load, NAMES"


@pytest.mark.parametrize("path", [p for p in python_files("scripts") if p.name not in ALGORITHM_BENCHMARKS],
                         ids=relative)
def test_scripts_reach_services_through_the_registry_and_build_rigs_from_a_rig_config(path):
    assert not {m for m in imported_modules(path) if service_of(m)}, "from services import load, NAMES"
    assert "Lockstep(" not in path.read_text(), "a lockstep rig comes from ait.rig.lockstep.compose(config)"


@pytest.mark.parametrize("path", [p for p in python_files("ait") if p.parts[-2:] != ("rig", "lockstep.py")
                                  and p.parts[-2:] != ("runtime", "lockstep.py")], ids=relative)
def test_the_platform_builds_lockstep_rigs_only_in_compose(path):
    assert "Lockstep(" not in path.read_text()


def test_the_registry_imports_every_service_by_a_statement_a_walker_sees():
    imported = {service_of(m) for m in imported_modules(REGISTRY)}
    assert imported - {None} == {service_of(load(name).__module__) for name in NAMES}, "servo_standby: servo's"


def test_ait_run_monitor_loads_neither_pybullet_nor_open3d():
    """The monitor is up within a second of its start and imports what it needs only."""
    process = subprocess.Popen([sys.executable, "-X", "importtime", "-m", "ait.cli", "run", "monitor",
                                "--url", "memq://"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _, err = process.communicate(timeout=3)
    except subprocess.TimeoutExpired:
        process.terminate()
        _, err = process.communicate(timeout=10)
    imported = {line.rsplit("|", 1)[1].strip() for line in err.splitlines() if line.startswith("import time:")}
    assert "services.monitor.service" in imported, err[-2000:]
    assert not [name for name in imported if name.split(".")[0] in HEAVY]


def test_ait_health_loads_only_the_bus_and_the_heartbeat():
    """Each container's healthcheck runs ``ait health`` every 30 s: ten loading numpy and the lockstep
    runner at once took the camera's CPU, and 13 % of its frames (the container check, CI)."""
    result = subprocess.run([sys.executable, "-X", "importtime", "-m", "ait.cli", "health", "nobody", "--url",
                             "memq://", "--timeout-s", "0.01"], capture_output=True, text=True, timeout=30)
    imported = {line.rsplit("|", 1)[1].strip() for line in result.stderr.splitlines()
                if line.startswith("import time:")}
    assert "ait.runtime.transport" in imported and "no heartbeat from nobody" in result.stderr, result.stderr[-2000:]
    assert not [name for name in imported if name.split(".")[0] in HEAVY + ("numpy", "scipy")]
    assert not [name for name in imported if name.startswith(("ait.runtime.lockstep", "ait.launcher", "services."))]
