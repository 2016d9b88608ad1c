import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="package")
def decoder_path(tmp_path_factory) -> Path:
    """A decoder for subject 1, written by the script an operator uses."""
    path = tmp_path_factory.mktemp("decoders") / "subject_1.npz"
    subprocess.run([sys.executable, str(REPO / "scripts" / "make_decoder.py"), str(path), "--seed", "3"],
                   check=True, capture_output=True)
    return path
