import textwrap

import pytest


@pytest.fixture
def compose_file(tmp_path):
    """Writes a compose file into the test's folder and returns its path."""
    def write(text: str):
        path = tmp_path / "compose.yaml"
        path.write_text(textwrap.dedent(text))
        return path
    return write
