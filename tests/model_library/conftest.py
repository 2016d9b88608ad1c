import pybullet
import pytest

from ait.model_library import LIBRARY_ENV_VAR
from tests.fixtures.model_library import LibraryCopy


@pytest.fixture
def library(tmp_path, monkeypatch) -> LibraryCopy:
    """A fresh copy of the library, which ``$AIT_MODEL_LIBRARY`` points the loaders at."""
    monkeypatch.setenv(LIBRARY_ENV_VAR, str(tmp_path))
    return LibraryCopy.make(tmp_path)


@pytest.fixture
def client():
    """A PyBullet DIRECT client with gravity."""
    client = pybullet.connect(pybullet.DIRECT)
    pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
    yield client
    pybullet.disconnect(client)
