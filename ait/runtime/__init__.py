"""The service runtime: declare a service once, run it in real time or in lockstep."""

from ait.runtime.lockstep import Lockstep
from ait.runtime.params import ParamError, param
from ait.runtime.service import Input, NoParams, Periodic, Service
from ait.runtime.trouble import Trouble

__all__ = ["Input", "Lockstep", "NoParams", "ParamError", "Periodic", "Service", "Trouble", "param"]
