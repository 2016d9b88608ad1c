"""The service runtime: declare a service once, run it in real time or in lockstep.

The names below load on first use (PEP 562), so that a tool needing one module of the runtime, such
as ``ait health`` needing the transport, does not load the lockstep runner and numpy with it.
"""

import importlib

_HOMES = {
    "Lockstep": "ait.runtime.lockstep",
    "ParamError": "ait.runtime.params",
    "param": "ait.runtime.params",
    "Input": "ait.runtime.service",
    "NoParams": "ait.runtime.service",
    "Periodic": "ait.runtime.service",
    "Service": "ait.runtime.service",
    "Trouble": "ait.runtime.trouble",
}

__all__ = sorted(_HOMES)


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOMES[name]), name)
    globals()[name] = value
    return value
