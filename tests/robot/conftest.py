import pybullet
import pytest

from ait.robot.description import load_description
from ait.robot.pybullet_robot import load_robot


@pytest.fixture(scope="session")
def desc():
    return load_description()


@pytest.fixture
def robot():
    """The robot in a fresh headless client, with gravity, stepping at 500 Hz."""
    client = pybullet.connect(pybullet.DIRECT)
    pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
    pybullet.setTimeStep(1 / 500, physicsClientId=client)  # the WAM's control rate
    yield load_robot(client)
    pybullet.disconnect(client)
