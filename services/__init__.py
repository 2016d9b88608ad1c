"""The rig's services, by the name that ``ait run``, the launcher and ``compose.yaml`` use.

Installed as ``ait.services``; each service is a module or package here whose class derives from
``ait.runtime.Service``.
"""

import importlib

REGISTRY: dict[str, str] = {
    "assist": "ait.services.assist:Assist",
    "camera": "ait.services.camera:Camera",
    "decoder": "ait.services.decoder:Decoder",
    "emulator": "ait.services.emulator:Emulator",
    "monitor": "ait.services.monitor:Monitor",
    "perception": "ait.services.perception.service:Perception",
    "servo": "ait.services.servo:Servo",
    "sim_objects": "ait.services.sim_objects:SimObjects",
    "subject": "ait.services.subject:Subject",
    "teleop": "ait.services.teleop:Teleop",
    "trials": "ait.services.trials:Trials",
}


def load(name: str) -> type:
    """The service class for a registered name, or for a ``module:Class`` path."""
    path = REGISTRY.get(name, name)
    if ":" not in path:
        raise KeyError(f"unknown service {name!r}; known: {', '.join(sorted(REGISTRY))} "
                       f"(or give module:Class)")
    module, _, attr = path.partition(":")
    return getattr(importlib.import_module(module), attr)
