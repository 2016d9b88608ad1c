"""Processes scheduled as on a real control computer. A control loop asks for SCHED_FIFO where the
system allows it (root, CAP_SYS_NICE or an ``rtprio`` limit: compose.yaml's ``cap_add``, and under
cgroup v1 the real-time time compose.rt.yaml gives), else a raised nice, else stays as it was; a
background service (vision) lowers its nice, so that the user's commands go first on a busy
machine. Each logs and reports what it got.

The priority is a thread's: a process asks for it before LCM starts its receive thread, which
inherits it (the loop waits on that thread for every message; left a normal thread, it waited
behind the camera and perception, and the arm's watchdog fired with the bus on time). A FIFO thread
runs before every normal one whenever it is ready, so the 500 Hz loops keep their deadlines while
the camera and perception take the rest of the machine; the kernel's real-time throttling
(``sched_rt_runtime_us``) still leaves the others 5 % of each core if one spins.
"""

import os
from dataclasses import dataclass

NICE_FALLBACK = -10  # when FIFO is refused: above every normal process of the rig
BACKGROUND_NICE = 10  # a background service's: about 1/90 of a core's share beside a normal process


@dataclass(frozen=True)
class Scheduling:
    """What the process got: ``fifo`` (``priority`` 1..99), ``nice`` (``priority`` the nice value)
    or ``normal`` (the nice value it had)."""

    policy: str
    priority: int
    why: str = ""  # why it is not what was asked for

    def describe(self) -> str:
        got = f"SCHED_FIFO priority {self.priority}" if self.policy == "fifo" else f"nice {self.priority}"
        return got + (f" ({self.why})" if self.why else "")

    @property
    def metrics(self) -> dict[str, float]:
        """For the heartbeat: the FIFO priority (0: none), the nice value, and how many of the
        process's threads run at FIFO (the loop's and the bus's receive thread: 2)."""
        return {"rt_priority": float(self.priority if self.policy == "fifo" else 0),
                "nice": float(os.getpriority(os.PRIO_PROCESS, 0)),
                "rt_threads": float(fifo_threads())}


def fifo_threads() -> int:
    """How many of this process's threads are SCHED_FIFO (0 where the system cannot tell)."""
    try:
        tids = [int(tid) for tid in os.listdir("/proc/self/task")]
    except OSError:
        return 0
    count = 0
    for tid in tids:
        try:
            count += os.sched_getscheduler(tid) == os.SCHED_FIFO
        except OSError:  # the thread ended meanwhile
            pass
    return count


def lower_priority() -> Scheduling:
    """Nice ``BACKGROUND_NICE``, which any process may take."""
    os.setpriority(os.PRIO_PROCESS, 0, BACKGROUND_NICE)
    return Scheduling("nice", BACKGROUND_NICE)


def raise_priority(fifo_priority: int) -> Scheduling:
    """SCHED_FIFO at ``fifo_priority``, else nice ``NICE_FALLBACK``, else the nice it has."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(fifo_priority))
        return Scheduling("fifo", fifo_priority)
    except OSError as exc:
        refused = f"SCHED_FIFO refused: {exc.strerror}"
    try:
        os.setpriority(os.PRIO_PROCESS, 0, NICE_FALLBACK)
        return Scheduling("nice", NICE_FALLBACK, refused)
    except OSError as exc:
        return Scheduling("normal", os.getpriority(os.PRIO_PROCESS, 0), f"{refused}; nice refused: {exc.strerror}")
