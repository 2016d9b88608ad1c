"""The rig's services, by the names that ``ait run``, the launcher, ``compose.yaml`` and the rig
config use.

This is the one module that imports every service; a service imports only ``ait`` and its own
modules. :func:`load` imports just the service asked for, so that ``ait run monitor`` loads neither
PyBullet nor open3d, and its imports are plain statements that tools following imports can see.
"""

from importlib import import_module

from ait.config_error import ConfigError
from ait.runtime.service import Service

# In the rig's start order, which is also the order in which lockstep breaks ties between services.
NAMES = ("emulator", "servo", "servo_standby", "assist", "camera", "perception", "sim_objects", "subject", "decoder",
         "teleop", "trials", "calibration", "monitor")


class UnknownService(ConfigError):
    """A name that is neither registered nor a ``module:Class`` path."""

    def __str__(self) -> str:
        return f"unknown service {self.args[0]!r}; known: {', '.join(NAMES)} (or give module:Class)"


def load(name: str) -> type[Service]:
    """The service class registered as ``name``, or the one a ``module:Class`` path names (a service
    outside the rig: a test's, a lab's own)."""
    match name:
        case "emulator":
            from services.emulator import Emulator as service
        case "servo":
            from services.servo import Servo as service
        case "servo_standby":
            from services.servo import StandbyServo as service
        case "assist":
            from services.assist import Assist as service
        case "camera":
            from services.camera import Camera as service
        case "perception":
            from services.perception.service import Perception as service
        case "sim_objects":
            from services.sim_objects import SimObjects as service
        case "subject":
            from services.subject import Subject as service
        case "decoder":
            from services.decoder import Decoder as service
        case "teleop":
            from services.teleop import Teleop as service
        case "trials":
            from services.trials import Trials as service
        case "calibration":
            from services.calibration import Calibration as service
        case "monitor":
            from services.monitor import Monitor as service
        case _ if ":" in name:
            module, _, attr = name.partition(":")
            service = getattr(import_module(module), attr)
        case _:
            raise UnknownService(name)
    return service
