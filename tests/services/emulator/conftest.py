import pytest

from ait import msgs
from ait.contract import CHANNELS
from ait.runtime import Lockstep
from services.emulator import Emulator
from services.emulator.service import EmulatorParams


class Rig:
    """The emulator in lockstep, with what it publishes kept by channel."""

    def __init__(self, sim: Lockstep, emulator: Emulator):
        self.sim, self.emulator = sim, emulator
        self.received: dict[str, list] = {}
        for channel in Emulator.outputs:
            sim.tap(channel, self._keeper(channel, CHANNELS[channel].type))

    def _keeper(self, channel, msg_type):
        def keep(_channel, data, now):
            self.received.setdefault(channel, []).append(msg_type.decode(data))
        return keep

    def last(self, channel: str):
        return self.received[channel][-1]

    def truth(self, name: str) -> msgs.sim_object_t:
        return next(o for o in self.last("SIM_TRUTH").objects if o.name == name)


def build_rig(params: EmulatorParams = EmulatorParams(), *others) -> Rig:
    """The emulator and ``others`` in lockstep, started; close it with ``rig.sim.close()``."""
    sim = Lockstep(seed=1)
    emulator = sim.add(Emulator, params)
    extra = [sim.add(other) for other in others]
    rig = Rig(sim, emulator)
    rig.others = extra
    sim.start()
    return rig


@pytest.fixture
def rig_with():
    """rig_with(EmulatorParams(...), Other, ...) builds a rig, closed after the test."""
    rigs = []

    def build(*args) -> Rig:
        rigs.append(build_rig(*args))
        return rigs[-1]

    yield build
    for rig in rigs:
        rig.sim.close()
