import struct
import subprocess
import zipfile

import pytest

from ait import msgs
from ait.cli import main
from ait.tools import spy
from ait.tools.lcm_install import java_dir
from ait.tools.msggen import message_files

MESSAGE_TYPES = [path.stem for path in message_files()]

PRINT_FINGERPRINTS = """
public class PrintFingerprints {
    public static void main(String[] names) throws Exception {
        for (String name : names) {
            Class<?> type = Class.forName("msgs." + name);
            System.out.println(name + " " + type.getField("LCM_FINGERPRINT").getLong(null));
        }
    }
}
"""


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("java")


@pytest.fixture(scope="module")
def jar(cache_dir):
    return spy.build_jar(cache_dir)


def test_jar_holds_one_class_per_message_file(jar):
    with zipfile.ZipFile(jar) as archive:
        classes = {name for name in archive.namelist() if name.endswith(".class")}
    assert classes == {f"msgs/{name}.class" for name in MESSAGE_TYPES}


def test_java_fingerprints_match_python(jar, tmp_path):
    (tmp_path / "PrintFingerprints.java").write_text(PRINT_FINGERPRINTS)
    subprocess.run(["javac", "-d", str(tmp_path), str(tmp_path / "PrintFingerprints.java")],
                   check=True)
    classpath = f"{tmp_path}:{jar}:{java_dir() / 'lcm.jar'}"
    output = subprocess.run(["java", "-cp", classpath, "PrintFingerprints", *MESSAGE_TYPES],
                            check=True, capture_output=True, text=True).stdout
    java = {name: int(value) for name, value in (line.split() for line in output.splitlines())}
    # Java has no unsigned long: compare as signed on both sides
    python = {name: struct.unpack(">q", getattr(msgs, name)._get_packed_fingerprint())[0]
              for name in MESSAGE_TYPES}
    assert java == python


def test_second_build_reuses_the_cached_jar(jar, cache_dir):
    mtime = jar.stat().st_mtime_ns
    assert spy.build_jar(cache_dir) == jar
    assert jar.stat().st_mtime_ns == mtime
    assert list(cache_dir.iterdir()) == [jar]


def test_missing_jdk_names_the_debian_package(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(RuntimeError, match="javac.*openjdk-17-jdk-headless"):
        spy.build_jar(tmp_path / "java")


def test_build_only_prints_the_jar(jar, cache_dir, monkeypatch, capsys):
    monkeypatch.setattr(spy, "CACHE_DIR", cache_dir)
    assert main(["spy", "--build-only"]) == 0
    assert capsys.readouterr().out.strip() == str(jar)


def test_without_display_builds_and_says_why_it_cannot_start(jar, cache_dir, monkeypatch, capsys):
    monkeypatch.setattr(spy, "CACHE_DIR", cache_dir)
    monkeypatch.delenv("DISPLAY", raising=False)
    assert main(["spy"]) == 1
    error = capsys.readouterr().err
    assert "no DISPLAY" in error and str(jar) in error
