"""``ait spy``: lcm-spy with the rig's message types, so it shows fields instead of byte counts.

lcm-spy decodes only the types it finds on its CLASSPATH, as compiled Java classes. The jar of
them is cached under a hash of the ``.lcm`` files: it is rebuilt only when the contract changes.
"""

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from ait.runtime.transport import bus_url
from ait.tools.lcm_install import java_dir, native_binary
from ait.tools.msggen import REPO, generate_java, message_files

CACHE_DIR = REPO / ".cache" / "java"
JDK_PACKAGE = "openjdk-17-jdk-headless"
JAVA_RELEASE = "8"  # what lcm.jar itself is built for: runs on any JVM the lab has


def build_jar(cache_dir: Path | None = None) -> Path:
    """The jar of all message types, built only if no jar of the current ``.lcm`` files exists."""
    cache_dir = cache_dir or CACHE_DIR
    jar = cache_dir / f"msgs-{_messages_digest()}.jar"
    if jar.exists():
        return jar
    javac, jar_tool = _jdk_tool("javac"), _jdk_tool("jar")
    cache_dir.mkdir(parents=True, exist_ok=True)
    partial = jar.with_name(jar.name + ".partial")
    with tempfile.TemporaryDirectory() as tmp:
        sources = generate_java(Path(tmp, "src"))
        classes = Path(tmp, "classes")
        _run([javac, "--release", JAVA_RELEASE, "-cp", str(java_dir() / "lcm.jar"),
              "-d", str(classes), *map(str, sources)])
        _run([jar_tool, "cf", str(partial), "-C", str(classes), "."])
    for stale in cache_dir.glob("msgs-*.jar"):
        stale.unlink()
    partial.replace(jar)  # atomic: a concurrent `ait spy` never loads a half-written jar
    return jar


def _messages_digest() -> str:
    digest = hashlib.sha256()
    for path in message_files():
        content = path.read_bytes()
        digest.update(f"{path.name}\0{len(content)}\0".encode() + content)
    return digest.hexdigest()[:16]


def _jdk_tool(name: str) -> str:
    path = shutil.which(name)
    if path is None:
        raise RuntimeError(f"{name} not found on PATH: compiling the message types for lcm-spy "
                           f"needs a JDK (Debian: apt-get install {JDK_PACKAGE})")
    return path


def _run(command: list[str]) -> None:
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"{Path(command[0]).name} failed:\n{result.stderr.strip()}")


def run(args) -> int:
    try:
        jar = build_jar()
    except (RuntimeError, FileNotFoundError) as exc:
        print(f"ait spy: {exc}", file=sys.stderr)
        return 1
    if args.build_only:
        print(jar)
        return 0
    if not os.environ.get("DISPLAY"):
        print(f"ait spy: no DISPLAY set: lcm-spy is a Swing GUI and needs an X display "
              f"(log in with ssh -X, or record with lcm-logger and inspect with `ait log`).\n"
              f"The message jar is built: {jar}", file=sys.stderr)
        return 1
    classpath = os.pathsep.join(filter(None, [str(jar), os.environ.get("CLASSPATH")]))
    spy = str(native_binary("lcm-spy"))
    # exec: Ctrl-C and lcm-spy's exit status reach the user directly
    os.execve(spy, [spy, f"--lcm-url={bus_url(args.url)}"], {**os.environ, "CLASSPATH": classpath})


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("spy", help="watch the bus in lcm-spy, with the rig's types")
    parser.add_argument("--build-only", action="store_true",
                        help="only build the jar of message types and print its path")
    parser.add_argument("--url", help="LCM URL (default: $LCM_DEFAULT_URL, else the rig's)")
    parser.set_defaults(func=run)
