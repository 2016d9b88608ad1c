"""Where the lcm wheel keeps its native binaries and jars.

The wheel's console scripts (``lcm-logger`` on PATH) are Python wrappers; signals sent to them do
not reach the native program, so ``lcm-logger`` would not close its log on stop. The project runs
the native binaries from ``site-packages/bin`` instead.
"""

from pathlib import Path

import lcm

_ROOT = Path(lcm.__file__).resolve().parent.parent


def native_binary(name: str) -> Path:
    """Path of a native LCM program (``lcm-gen``, ``lcm-logger``, ``lcm-spy``, ...)."""
    path = _ROOT / "bin" / name
    if not path.exists():
        raise FileNotFoundError(f"{name} not found at {path}: is the lcm wheel installed?")
    return path


def java_dir() -> Path:
    """Folder holding ``lcm.jar`` and the jars lcm-spy needs."""
    path = _ROOT / "share" / "java"
    if not (path / "lcm.jar").exists():
        raise FileNotFoundError(f"lcm.jar not found in {path}: is the lcm wheel installed?")
    return path
