"""Generates the Python bindings ``ait/msgs`` from the ``.lcm`` files in ``messages/``.

The bindings are committed so that the project imports without a build step; a test regenerates
them and fails on any difference, so the committed code never drifts from the contract.
"""

import shutil
import subprocess
import tempfile
from pathlib import Path

from ait.tools.lcm_install import native_binary

REPO = Path(__file__).resolve().parents[2]
MESSAGES_DIR = REPO / "messages"
LCM_PACKAGE = "msgs"
PACKAGE_PREFIX = "ait"


def message_files(messages_dir: Path = MESSAGES_DIR) -> list[Path]:
    files = sorted(messages_dir.glob("*.lcm"))
    if not files:
        raise FileNotFoundError(f"no .lcm files in {messages_dir}")
    return files


def generate_python(dest: Path, messages_dir: Path = MESSAGES_DIR) -> Path:
    """Writes the bindings as ``dest/msgs`` and returns that folder."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(
            [str(native_binary("lcm-gen")), "--python", "--ppath", tmp,
             "--package-prefix", PACKAGE_PREFIX, *map(str, message_files(messages_dir))],
            check=True, capture_output=True, text=True,
        )
        target = dest / LCM_PACKAGE
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(Path(tmp) / PACKAGE_PREFIX / LCM_PACKAGE, target)
    return target


def generate_java(dest: Path, messages_dir: Path = MESSAGES_DIR) -> list[Path]:
    """Writes the Java sources under ``dest`` and returns them."""
    subprocess.run(
        [str(native_binary("lcm-gen")), "--java", "--jpath", str(dest),
         *map(str, message_files(messages_dir))],
        check=True, capture_output=True, text=True,
    )
    return sorted(dest.rglob("*.java"))


def main() -> None:
    target = generate_python(REPO / PACKAGE_PREFIX)
    print(f"wrote {len(list(target.glob('*_t.py')))} types to {target}")


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("msgs", help="regenerate ait/msgs from messages/*.lcm")
    parser.set_defaults(func=lambda args: main())


if __name__ == "__main__":  # when the bindings are too stale for `ait` itself to start
    main()
