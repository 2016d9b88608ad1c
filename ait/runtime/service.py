"""How a service states its contract, and the little it may ask of the runtime.

A service is a class that declares, at its top, its parameters, the channels it reads (each with
the method that handles it), the channels it writes and its periodic tasks::

    class Servo(Service):
        name = "servo"
        Params = ServoParams
        inputs = (Input("SERVO_TARGET", "on_target"), Input("WAM_STATE", "on_wam_state"))
        outputs = ("WAM_COMMAND", "HAND_COMMAND")
        periodic = (Periodic("step", hz=500),)

        def on_target(self, msg, now): ...     # now: runtime-clock utime (int, us)
        def step(self, now, dt): ...           # dt: s since the previous run

A task whose rate is a parameter names it instead: ``Periodic("tick", hz="rate_hz")``.

The runtime (real time or lockstep) reads those declarations, decodes and validates messages before
handlers see them, and passes time in. Services reach the outside only through ``self.ctx``:
``publish``, a seeded ``rng``, a ``log``, ``metrics`` for the heartbeat, ``set_state`` and
``perf_counter`` to time their own work. They never import ``lcm`` or read the system clock.
"""

import logging
from dataclasses import dataclass
from typing import ClassVar, Protocol

import numpy as np

from ait.contract import channel as contract_channel


@dataclass(frozen=True)
class Input:
    """A subscription: messages on ``channel`` go to the method named ``handler``."""

    channel: str
    handler: str
    queue: int | None = None  # real-time subscription queue length; None: sized from the channel's rate


@dataclass(frozen=True)
class Periodic:
    """A periodic task: the method named ``method`` runs at ``hz`` on absolute deadlines; ``hz`` is
    a rate, or the name of the parameter (or property of the parameters) that gives it."""

    method: str
    hz: float | str

    def __post_init__(self):
        if not isinstance(self.hz, str) and not self.hz > 0:
            raise ValueError(f"periodic task {self.method}: rate must be positive, got {self.hz}")

    def at_rate_of(self, params) -> "Periodic":
        """This task with its rate read from ``params`` when the declaration names a parameter."""
        return Periodic(self.method, getattr(params, self.hz)) if isinstance(self.hz, str) else self

    @property
    def period_us(self) -> int:
        """The period in whole microseconds; a rate whose period is not one is refused."""
        exact = 1e6 / self.hz
        period = round(exact)
        if period < 1 or abs(period - exact) > 1e-3:
            raise ValueError(
                f"periodic task {self.method}: {self.hz} Hz is a period of {exact:.3f} us, not a whole "
                f"number of microseconds; give the rate as 1e6 / period_us (e.g. 33 Hz bins of 30 ms: "
                f"hz=1e6 / 30000)")
        return period


class Context(Protocol):
    """What the runtime offers a running service."""

    rng: np.random.Generator
    log: logging.Logger
    metrics: dict[str, float]

    def publish(self, channel: str, msg) -> None: ...

    def set_state(self, state: int, detail: str = "") -> None: ...

    def perf_counter(self) -> float: ...


@dataclass(frozen=True)
class NoParams:
    """For services without parameters."""


class Service:
    """Base of every service; see the module docstring for the declarations."""

    name: ClassVar[str]
    Params: ClassVar[type] = NoParams
    inputs: ClassVar[tuple[Input, ...]] = ()
    outputs: ClassVar[tuple[str, ...]] = ()
    periodic: ClassVar[tuple[Periodic, ...]] = ()
    # in real time, the SCHED_FIFO priority (1..99) its process asks for: the arm's loops' and the
    # user's commands' (as BRAND runs its nodes); 0: none
    realtime_priority: ClassVar[int] = 0
    # in real time, runs below every other service whenever both are ready (vision: its frames may
    # wait a few milliseconds, the user's commands and the arm's control may not)
    background: ClassVar[bool] = False

    def __init__(self, params, ctx: Context):
        self.params = params
        self.ctx = ctx

    def start(self, now: int) -> None:
        """Called once before the first message or task."""

    def stop(self, now: int) -> None:
        """Called once on shutdown; publishing here is still possible."""

    @classmethod
    def check_declarations(cls) -> None:
        """Raises ValueError when a declaration names an unknown channel, method or rate."""
        for item in cls.inputs:
            _channel(cls, item.channel)
            _method(cls, item.handler)
        for name in cls.outputs:
            _channel(cls, name)
        for task in cls.periodic:
            _method(cls, task.method)
            if isinstance(task.hz, str) and not hasattr(cls.Params, task.hz):
                raise ValueError(f"{cls.__qualname__}: task {task.method} takes its rate from {task.hz!r}, "
                                 f"which its parameters do not have")
            task.at_rate_of(cls.Params()).period_us  # noqa: B018 - raises on a rate not a whole number of us
        if not getattr(cls, "name", ""):
            raise ValueError(f"{cls.__qualname__} declares no name")


def _method(cls: type, name: str) -> None:
    if not callable(getattr(cls, name, None)):
        raise ValueError(f"{cls.__qualname__} declares {name!r}, which is not one of its methods")


def _channel(cls: type, name: str) -> None:
    try:
        contract_channel(name)
    except KeyError as exc:
        raise ValueError(f"{cls.__qualname__}: {exc.args[0]}") from None
